// The ranks of an MPI job that share one calibration (`mpirun -np N terron
// calibrate FILE`). Rank 0 runs the calibration's stages: it fits, inverts,
// decides the next iteration and writes every result; the other ranks only
// run the cases each stage hands out (lab_cases.cpp) and the specimens.
// Without MPI (built without it, or started without mpirun/srun) the team is
// one rank and every call here is trivial, so the serial program is the
// 1-rank case of the same code.
//
// Only the thread that called start() talks to MPI (MPI_THREAD_FUNNELED):
// the cases' worker threads never do.
#pragma once
#include <string>
#include <vector>

#include "core/error.hpp"

namespace terron {

// Thrown on a worker rank when rank 0 has stopped the job (its own error,
// which rank 0 reports): the worker ends quietly instead of repeating it.
class TeamStopped : public Error {
 public:
  using Error::Error;
};

namespace team {

// Starts MPI when this process was launched by an MPI launcher (mpirun,
// mpiexec, srun: their environment says so), and does nothing otherwise, so
// a plain `terron` never pays for or depends on an MPI runtime.
void start(int& argc, char**& argv);
void finish();
// Ends every rank of the job with `code` (a worker's error that rank 0 cannot
// be told about in a collective).
[[noreturn]] void abort_job(int code);

bool built_with_mpi();
int rank();        // 0 without MPI
int size();        // 1 without MPI
bool is_root();    // rank() == 0
int local_size();  // ranks on this node (they share its cores)

// The cores each rank of this node may use for its cases: the machine's cores
// divided among the node's ranks, never less than one.
int cores_per_rank();

// Collectives (every rank calls them in the same order). broadcast: rank 0's
// text to every rank. gather: every rank's text, in rank order, at rank 0
// (empty elsewhere).
std::string broadcast(const std::string& text_at_root);
std::vector<std::string> gather(const std::string& text);

}  // namespace team
}  // namespace terron
