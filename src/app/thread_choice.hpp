// The default thread count, chosen so that a run beside other busy processes
// is never slower than one thread: OpenMP threads that spin at barriers on a
// core that another process holds wait a scheduler time slice at every one
// (measured on 2 cores beside one busy process: 2 spinning threads 10x slower
// than 1; BENCHMARKS.md).
#pragma once

namespace terron {

// Makes OpenMP threads sleep at once at barriers instead of spinning, unless the user set
// OMP_WAIT_POLICY or GOMP_SPINCOUNT. libgomp reads them only when it is loaded, before
// main(), so the program starts itself again with the setting (once; on failure it goes on).
void prefer_passive_openmp_wait(char** argv);

// Threads for a run that did not name a count: the cores that no other process kept busy
// over a short sample of /proc/stat (at least 1). `busy_cores` is set to what was seen.
int idle_core_count(double& busy_cores);

}  // namespace terron
