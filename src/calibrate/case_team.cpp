#include "calibrate/case_team.hpp"

#include <sched.h>

#include <algorithm>
#include <cstdlib>
#include <string>
#include <thread>

#ifdef TERRON_HAVE_MPI
#include <mpi.h>
#endif

namespace terron::team {

namespace {

#ifdef TERRON_HAVE_MPI
bool g_started = false;
#endif
int g_rank = 0, g_size = 1, g_local_size = 1;

// Open MPI's mpirun, MPICH/Intel's hydra, PMIx and Slurm's srun each set one
// of these in every process they start.
bool launched_by_mpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK", "MPI_LOCALNRANKS"})
    if (std::getenv(v)) return true;
  return false;
}

#ifdef TERRON_HAVE_MPI
void check(int rc, const char* what) {
  if (rc != MPI_SUCCESS) throw Error(std::string("MPI: ") + what + " failed (error " +
                                     std::to_string(rc) + ")");
}
#endif

}  // namespace

bool built_with_mpi() {
#ifdef TERRON_HAVE_MPI
  return true;
#else
  return false;
#endif
}

void start(int& argc, char**& argv) {
#ifdef TERRON_HAVE_MPI
  if (g_started || !launched_by_mpi()) return;
  int provided = 0;
  check(MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
  g_started = true;
  if (provided < MPI_THREAD_FUNNELED)
    throw Error("MPI: the library gives no thread support (MPI_THREAD_FUNNELED needed)");
  MPI_Comm_rank(MPI_COMM_WORLD, &g_rank);
  MPI_Comm_size(MPI_COMM_WORLD, &g_size);
  MPI_Comm node;
  MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, g_rank, MPI_INFO_NULL, &node);
  MPI_Comm_size(node, &g_local_size);
  MPI_Comm_free(&node);
#else
  (void)argc, (void)argv;
  // Several copies of a build without MPI would each run the whole calibration into one folder.
  bool several = false;
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "SLURM_NTASKS"})
    if (const char* n = std::getenv(v)) several = several || std::atoi(n) > 1;
  if (launched_by_mpi() && several)
    throw Error("started by mpirun with several ranks, but this terron was built without MPI "
                "(install libopenmpi-dev and rebuild; CMake then finds it)");
#endif
}

void finish() {
#ifdef TERRON_HAVE_MPI
  if (g_started) MPI_Finalize();
  g_started = false;
#endif
}

void abort_job(int code) {
#ifdef TERRON_HAVE_MPI
  if (g_started) MPI_Abort(MPI_COMM_WORLD, code);
#endif
  std::exit(code);
}

int rank() { return g_rank; }
int size() { return g_size; }
bool is_root() { return g_rank == 0; }
int local_size() { return g_local_size; }

int cores_per_rank() {
  const int cores = int(std::max(1u, std::thread::hardware_concurrency()));
  int share = std::max(1, cores / std::max(1, g_local_size));
  // A launcher may bind a rank to fewer cores (Open MPI binds each of 2 ranks
  // to one core): more threads than that would only take turns on them.
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0) share = std::min(share, CPU_COUNT(&set));
  return std::max(1, share);
}

std::string broadcast(const std::string& text_at_root) {
#ifdef TERRON_HAVE_MPI
  if (g_size > 1) {
    unsigned long long n = text_at_root.size();
    check(MPI_Bcast(&n, 1, MPI_UNSIGNED_LONG_LONG, 0, MPI_COMM_WORLD), "MPI_Bcast");
    std::string text = g_rank == 0 ? text_at_root : std::string(std::size_t(n), '\0');
    // In pieces: MPI counts are int.
    for (std::size_t at = 0; at < text.size(); at += std::size_t(1) << 30) {
      const int piece = int(std::min<std::size_t>(text.size() - at, std::size_t(1) << 30));
      check(MPI_Bcast(text.data() + at, piece, MPI_CHAR, 0, MPI_COMM_WORLD), "MPI_Bcast");
    }
    return text;
  }
#endif
  return text_at_root;
}

std::vector<std::string> gather(const std::string& text) {
#ifdef TERRON_HAVE_MPI
  if (g_size > 1) {
    // Point to point to rank 0 in rank order: no int-sized displacement limits.
    std::vector<std::string> all;
    if (g_rank != 0) {
      unsigned long long n = text.size();
      check(MPI_Send(&n, 1, MPI_UNSIGNED_LONG_LONG, 0, 1, MPI_COMM_WORLD), "MPI_Send");
      for (std::size_t at = 0; at < text.size(); at += std::size_t(1) << 30) {
        const int piece = int(std::min<std::size_t>(text.size() - at, std::size_t(1) << 30));
        check(MPI_Send(text.data() + at, piece, MPI_CHAR, 0, 2, MPI_COMM_WORLD), "MPI_Send");
      }
      return all;
    }
    all.push_back(text);
    for (int r = 1; r < g_size; ++r) {
      unsigned long long n = 0;
      check(MPI_Recv(&n, 1, MPI_UNSIGNED_LONG_LONG, r, 1, MPI_COMM_WORLD, MPI_STATUS_IGNORE),
            "MPI_Recv");
      std::string t(std::size_t(n), '\0');
      for (std::size_t at = 0; at < t.size(); at += std::size_t(1) << 30) {
        const int piece = int(std::min<std::size_t>(t.size() - at, std::size_t(1) << 30));
        check(MPI_Recv(t.data() + at, piece, MPI_CHAR, r, 2, MPI_COMM_WORLD, MPI_STATUS_IGNORE),
              "MPI_Recv");
      }
      all.push_back(std::move(t));
    }
    return all;
  }
#endif
  return {text};
}

}  // namespace terron::team
