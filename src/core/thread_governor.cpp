#include "core/thread_governor.hpp"

#include <omp.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

namespace terron {

namespace {
thread_local std::unique_ptr<ThreadGovernor> current_governor;
// Two samples apart at least this long: /proc/stat counts in 10 ms jiffies.
constexpr double kSampleSeconds = 0.5;
}  // namespace

ThreadGovernor* thread_governor() { return current_governor.get(); }
void set_thread_governor(std::unique_ptr<ThreadGovernor> g) { current_governor = std::move(g); }

bool read_machine_cpu(long long& total, long long& idle) {
  std::ifstream in("/proc/stat");
  std::string label;
  if (!(in >> label) || label != "cpu") return false;
  total = idle = 0;
  long long v = 0;
  for (int field = 0; field < 8 && in >> v; ++field) {
    total += v;
    if (field == 3 || field == 4) idle += v;  // idle and iowait
  }
  return total > 0;
}

bool read_own_cpu(long long& own) {
  std::ifstream in("/proc/self/stat");
  std::string line;
  if (!std::getline(in, line)) return false;
  // The command name (field 2) may hold spaces; the fields after it follow its ')'.
  const std::size_t close = line.rfind(')');
  if (close == std::string::npos) return false;
  // Read without exceptions: the governor runs inside a step, and a /proc line it cannot
  // read must only leave the thread count as it is.
  std::istringstream rest(line.substr(close + 1));
  std::string field;
  long long utime = -1, stime = -1;
  for (int k = 3; k <= 15 && rest >> field; ++k) {
    char* end = nullptr;
    const long long v = std::strtoll(field.c_str(), &end, 10);
    const bool number = end && *end == '\0';
    if (k == 14 && number) utime = v;
    if (k == 15 && number) stime = v;
  }
  if (utime < 0 || stime < 0) return false;
  own = utime + stime;
  return true;
}

ThreadGovernor::ThreadGovernor(int max_threads, bool report)
    : max_threads_(max_threads < 1 ? 1 : max_threads),
      threads_(omp_get_max_threads()),
      allowed_(threads_),
      report_(report),
      last_(std::chrono::steady_clock::now()),
      last_read_(last_) {}

int ThreadGovernor::threads_for(double others_busy, int cores, int max_threads) {
  const int left = int(std::lround(cores - others_busy));
  return left < 1 ? 1 : (left > max_threads ? max_threads : left);
}

void ThreadGovernor::on_clock_read() {
  const auto now = std::chrono::steady_clock::now();
  const double seconds = std::chrono::duration<double>(now - last_read_).count();
  last_read_ = now;
  sample_load_if_due(now);
  const int want = probe_.update(kStepsBetweenClockReads, seconds, allowed_);
  if (want != threads_) {
    threads_ = want;
    omp_set_num_threads(want);
  }
  report_probe_choice();
}

void ThreadGovernor::report_probe_choice() {
  const int chosen = probe_.chosen();
  if (chosen == 0 || chosen == reported_choice_) return;
  // Quiet while the choice is the allowed count it started from: nothing changed.
  const bool news = chosen < allowed_ || reported_choice_ != 0;
  reported_choice_ = chosen;
  if (!report_ || !news) return;
  std::fprintf(stderr,
               "terron: measured on this run: %.0f steps/s on 1 thread, %.0f on %d: running on "
               "%d thread%s\n",
               probe_.rate_one(), probe_.rate_allowed(), allowed_, chosen, chosen == 1 ? "" : "s");
}

void ThreadGovernor::sample_load_if_due(std::chrono::steady_clock::time_point now) {
  if (have_sample_ && std::chrono::duration<double>(now - last_).count() < kSampleSeconds) return;
  long long total = 0, idle = 0, own = 0;
  if (!read_machine_cpu(total, idle) || !read_own_cpu(own)) return;
  const bool first = !have_sample_;
  const long long dt = total - total0_, di = idle - idle0_, down = own - own0_;
  total0_ = total, idle0_ = idle, own0_ = own, last_ = now, have_sample_ = true;
  if (first || dt <= 0) return;
  const int cores = omp_get_num_procs();
  // Busy jiffies that are not ours, in cores.
  const double others = double(dt - di - down) / (double(dt) / cores);
  const int want = threads_for(others, cores, max_threads_);
  // Two samples in a row (about a second) before a change: a short job does not flap it.
  if (want == allowed_) {
    pending_count_ = 0;
    return;
  }
  if (want != pending_) pending_ = want, pending_count_ = 0;
  if (++pending_count_ < 2) return;
  if (report_)
    std::fprintf(stderr, "terron: other processes now keep %.1f of %d cores busy: %d thread%s\n",
                 others < 0 ? 0.0 : others, cores, want, want == 1 ? "" : "s");
  allowed_ = want;
  reported_choice_ = 0;  // the probe measures again within the new allowance
  pending_count_ = 0;
}

}  // namespace terron
