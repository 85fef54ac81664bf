#include "core/thread_probe.hpp"

namespace terron {

int ThreadProbe::update(std::int64_t steps, double seconds, int allowed) {
  if (allowed < 1) allowed = 1;
  if (allowed != allowed_) {
    // The load changed what is allowed: measure again from a fresh start (with one thread
    // allowed there is nothing to measure).
    allowed_ = allowed;
    stage_ = Stage::warmup;
    elapsed_ = 0, steps_ = 0;
    chosen_ = 0;
    return allowed;
  }
  if (allowed == 1) return 1;
  elapsed_ += seconds;
  steps_ += steps;
  switch (stage_) {
    case Stage::warmup:
    case Stage::hold: {
      const double wait = stage_ == Stage::warmup ? s_.warmup_s : s_.hold_s;
      if (elapsed_ < wait) return chosen_ > 0 ? chosen_ : allowed;
      stage_ = Stage::many_before, elapsed_ = 0, steps_ = 0;
      return allowed;
    }
    default:
      if (elapsed_ < s_.window_s) return stage_ == Stage::one ? 1 : allowed;
      return finish_window(allowed);
  }
}

int ThreadProbe::finish_window(int allowed) {
  const double rate = double(steps_) / elapsed_;
  elapsed_ = 0, steps_ = 0;
  if (stage_ == Stage::many_before) {
    rate_before_ = rate;
    stage_ = Stage::one;
    return 1;
  }
  if (stage_ == Stage::one) {
    rate_one_ = rate;
    stage_ = Stage::many_after;
    return allowed;
  }
  rate_many_ = 0.5 * (rate_before_ + rate);
  chosen_ = rate_one_ > (1.0 + s_.margin) * rate_many_ ? 1 : allowed;
  stage_ = Stage::hold;
  return chosen_;
}

}  // namespace terron
