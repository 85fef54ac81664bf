// A progress line on stderr for a long loop: fraction done, step rate and
// time left, at most every `every` seconds of wall time. Off (silent) when
// constructed without a label.
#pragma once
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

#include "run/runner.hpp"

namespace terron {

class ProgressMeter {
 public:
  ProgressMeter() = default;
  explicit ProgressMeter(std::string label, double every_seconds = 10.0)
      : label_(std::move(label)), every_(every_seconds) {}

  // fraction in [0, 1]; steps taken so far by the loop; detail() (called
  // only when a line is printed) adds text after the percentage.
  template <class Detail>
  void update(double fraction, std::int64_t steps, Detail detail) {
    if (label_.empty()) return;
    const auto now = std::chrono::steady_clock::now();
    if (std::chrono::duration<double>(now - last_).count() < every_) return;
    last_ = now;
    const double el = std::chrono::duration<double>(now - start_).count();
    const double f = std::max(fraction, 1e-9);
    std::fprintf(stderr, "terron: %s: %5.1f %%%s, %.0f steps/s, %s left\n", label_.c_str(),
                 100 * fraction, std::string(detail()).c_str(), double(steps) / std::max(el, 1e-9),
                 duration_text(el / f * (1 - f)).c_str());
  }
  void update(double fraction, std::int64_t steps) {
    update(fraction, steps, [] { return std::string(); });
  }

 private:
  std::string label_;
  double every_ = 10.0;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now(), last_ = start_;
};

}  // namespace terron
