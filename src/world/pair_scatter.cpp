// Pass 3 of the pair forces: each interacting pair's force and torques onto its
// two particles. The sum on a particle is taken in list order, so that the
// result is bitwise the same for any thread count. On one thread that is a loop
// over the pairs; on several, each particle gathers its own pairs in list order
// (the same additions in the same order, so the same bits), which needs no
// lock and no serial pass (the serial scatter was ~27 % of a 2-thread step on
// the 50,000-sphere bed, BENCHMARKS.md).
#include "core/parallel.hpp"
#include "world/world.hpp"

namespace terron {

void World::build_pairs_of_particle() {
  const std::size_t n = p.size(), np = nl.size();
  pairs_of_particle_start_.assign(n + 1, 0);
  for (std::size_t k = 0; k < np; ++k) {
    ++pairs_of_particle_start_[nl.pi[k] + 1];
    ++pairs_of_particle_start_[nl.pj[k] + 1];
  }
  for (std::size_t i = 0; i < n; ++i)
    pairs_of_particle_start_[i + 1] += pairs_of_particle_start_[i];
  pairs_of_particle_.resize(2 * np);
  std::vector<Index> fill(pairs_of_particle_start_.begin(), pairs_of_particle_start_.end() - 1);
  for (std::size_t k = 0; k < np; ++k) {  // k ascending: each particle's row is in list order
    pairs_of_particle_[fill[nl.pi[k]]++] = Index(2 * k);
    pairs_of_particle_[fill[nl.pj[k]]++] = Index(2 * k + 1);
  }
  pairs_of_particle_build_ = nl.builds;
}

void World::scatter_pair_forces() {
  const std::int64_t na = std::int64_t(active_.size());
  if (!use_threads(na)) {
    for (std::int64_t q = 0; q < na; ++q) {
      const Index k = active_[q];
      const Index i = nl.pi[k], j = nl.pj[k];
      p.f[i] += pair_force_[q];
      p.f[j] -= pair_force_[q];
      p.t[i] += pair_torque_i_[q];
      p.t[j] += pair_torque_j_[q];
    }
    return;
  }
  if (pairs_of_particle_build_ != nl.builds || pairs_of_particle_start_.size() != p.size() + 1 ||
      pairs_of_particle_.size() != 2 * nl.size())
    build_pairs_of_particle();
  const std::int64_t np = std::int64_t(nl.size()), n = std::int64_t(p.size());
  active_slot_.resize(std::size_t(np));
#pragma omp parallel
  {
#pragma omp for schedule(static)
    for (std::int64_t k = 0; k < np; ++k) active_slot_[k] = -1;
#pragma omp for schedule(static)
    for (std::int64_t q = 0; q < na; ++q) active_slot_[active_[q]] = Index(q);
#pragma omp for schedule(static)
    for (std::int64_t i = 0; i < n; ++i) {
      Vec3 f = p.f[i], t = p.t[i];
      for (Index e = pairs_of_particle_start_[i]; e < pairs_of_particle_start_[i + 1]; ++e) {
        const Index entry = pairs_of_particle_[e];
        const Index q = active_slot_[entry >> 1];
        if (q < 0) continue;
        if (entry & 1) {
          f -= pair_force_[q];
          t += pair_torque_j_[q];
        } else {
          f += pair_force_[q];
          t += pair_torque_i_[q];
        }
      }
      p.f[i] = f;
      p.t[i] = t;
    }
  }
}

}  // namespace terron
