#include "app/thread_choice.hpp"

#include <omp.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <thread>

#include "core/thread_governor.hpp"

namespace terron {

void bound_openmp_spin(char** argv) {
  if (std::getenv("OMP_WAIT_POLICY") || std::getenv("GOMP_SPINCOUNT")) return;
  if (setenv("GOMP_SPINCOUNT", "1000", 1) != 0) return;
  execv("/proc/self/exe", argv);
  // Still here: the re-start failed (no /proc); run with libgomp's default.
}

int idle_core_count(double& busy_cores) {
  const int cores = omp_get_num_procs();
  long long t0 = 0, i0 = 0, t1 = 0, i1 = 0;
  busy_cores = 0;
  if (!read_machine_cpu(t0, i0)) return cores;
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  if (!read_machine_cpu(t1, i1) || t1 <= t0) return cores;
  const double busy = 1.0 - double(i1 - i0) / double(t1 - t0);
  busy_cores = busy * cores;
  // A neighbour that holds a whole core removes it; a core half-used by a short job stays.
  const int idle = int(std::lround(cores - busy_cores));
  return idle < 1 ? 1 : (idle > cores ? cores : idle);
}

}  // namespace terron
