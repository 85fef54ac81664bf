#include "core/memory_guard.hpp"

#include <unistd.h>

#include <cmath>
#include <fstream>
#include <sstream>

namespace terron {

namespace {

double total_memory_bytes() {
  std::ifstream in("/proc/meminfo");
  std::string key;
  double kb = 0;
  while (in >> key >> kb) {
    if (key == "MemTotal:") return kb * 1024.0;
    in.ignore(1 << 10, '\n');
  }
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
  return pages > 0 && page > 0 ? double(pages) * double(page) : 0.0;
}

// A container's limit (cgroup v2, then v1), which /proc/meminfo does not show;
// 0 when there is none ("max", or v1's huge "unlimited" value).
double cgroup_limit_bytes() {
  for (const char* f :
       {"/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"}) {
    std::ifstream in(f);
    double v = 0;
    if (in >> v && v > 0 && v < 1e18) return v;
  }
  return 0.0;
}

}  // namespace

double machine_memory_bytes() {
  const double total = total_memory_bytes(), limit = cgroup_limit_bytes();
  return limit > 0 && (total <= 0 || limit < total) ? limit : total;
}

double particles_in_volume(double volume, double radius_min, double radius_max) {
  const double r = 0.5 * (radius_min + radius_max);
  return 0.64 * volume / (4.0 / 3.0 * M_PI * r * r * r);
}

static std::string gigabytes(double bytes) {
  std::ostringstream os;
  os.precision(bytes < 1e10 ? 2 : 3);
  os << (bytes < 1e10 ? std::fixed : std::defaultfloat) << bytes / 1e9 << " GB";
  return os.str();
}

std::string memory_refusal(double particles) {
  const double need = particles * kBytesPerParticle, have = machine_memory_bytes();
  // A NaN or infinite count (from absurd sizes) is refused as well.
  if (have <= 0 || (need < have && std::isfinite(need))) return "";
  std::ostringstream os;
  os.precision(3);
  os << "about " << particles << " particles would need about " << gigabytes(need) << " of memory ("
     << kBytesPerParticle << " B each), more than this machine's " << gigabytes(have);
  return os.str();
}

}  // namespace terron
