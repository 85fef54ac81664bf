#include "core/memory_guard.hpp"

#include <unistd.h>

#include <cmath>
#include <fstream>
#include <sstream>

namespace terron {

double machine_memory_bytes() {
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
  os << "about " << particles << " particles would need about " << gigabytes(need)
     << " of memory (" << kBytesPerParticle << " B each), more than this machine's "
     << gigabytes(have);
  return os.str();
}

}  // namespace terron
