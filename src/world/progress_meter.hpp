// A progress line on stderr for a long loop: fraction done, step rate and
// time left, at most every `every` seconds of wall time. Off (silent) when
// constructed without a label.
#pragma once
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

#include "world/runner.hpp"

namespace terron {

class ProgressMeter {
 public:
  ProgressMeter() = default;
  explicit ProgressMeter(std::string label, double every_seconds = 10.0)
      : label_(std::move(label)), every_(every_seconds) {}

  // fraction in [0, 1]; steps taken so far by the loop.
  void update(double fraction, std::int64_t steps) {
    if (label_.empty()) return;
    const auto now = std::chrono::steady_clock::now();
    if (std::chrono::duration<double>(now - last_).count() < every_) return;
    last_ = now;
    const double el = std::chrono::duration<double>(now - start_).count();
    const double f = std::max(fraction, 1e-9);
    std::fprintf(stderr, "terron: %s: %5.1f %%, %.0f steps/s, %s left\n", label_.c_str(),
                 100 * fraction, double(steps) / std::max(el, 1e-9),
                 duration_text(el / f * (1 - f)).c_str());
  }

 private:
  std::string label_;
  double every_ = 10.0;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now(), last_ = start_;
};

}  // namespace terron
