// The default thread count, chosen so that a run beside other busy processes
// is never slower than one thread: OpenMP threads that spin at barriers on a
// core that another process holds wait a scheduler time slice at every one
// (measured on 2 cores beside one busy process: 2 spinning threads 10x slower
// than 1; BENCHMARKS.md).
#pragma once

namespace terron {

// Bounds how long an OpenMP thread spins at a barrier before it sleeps (GOMP_SPINCOUNT=1000,
// about a microsecond, instead of libgomp's 300,000), unless the user set OMP_WAIT_POLICY or
// GOMP_SPINCOUNT. Measured on a settling bed (BENCHMARKS.md): alone, 3 % slower than the
// long spin and 20 % faster than sleeping at once; beside a busy process that started after
// the run chose its threads, 0.6x one thread instead of the long spin's 0.1x. libgomp reads
// the variable only when it is loaded, before main(), so the program starts itself again
// with it (once; if that fails it goes on with libgomp's default).
void bound_openmp_spin(char** argv);

// Threads for a run that did not name a count: the cores that no other process kept busy
// over a short sample of /proc/stat (at least 1). `busy_cores` is set to what was seen.
int idle_core_count(double& busy_cores);

}  // namespace terron
