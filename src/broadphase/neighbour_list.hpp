// Verlet list with a skin over a uniform cell grid. Pairs (i < j) within
// r_i + r_j + skin are listed; the list is rebuilt only when a particle (or a
// wall, see World) has moved more than half the skin since the last build.
// Per-pair contact history (tangential spring, bond state) lives here and is
// carried exactly across rebuilds, reorderings and particle removals.
#pragma once
#include <vector>

#include "core/periodic.hpp"
#include "core/types.hpp"
#include "particles/particle_store.hpp"

namespace terron {

struct PairHistory {
  std::vector<Vec3> shear;          // tangential spring force on i from j [N]
  std::vector<std::uint8_t> flags;  // kTouching | kBonded
  std::vector<double> delta0;       // bond rest overlap [m]
  std::vector<double> bond_damage;  // softening bond's lost strength fraction (contact/law.hpp)
  void resize(std::size_t n) {
    shear.assign(n, Vec3::Zero());
    flags.assign(n, 0);
    delta0.assign(n, 0.0);
    bond_damage.assign(n, 0.0);
  }
};

class NeighbourList {
 public:
  std::vector<Index> pi, pj;  // pair endpoints, pi < pj
  PairHistory history;
  std::vector<Vec3> x_ref;  // positions at the last build
  double skin = 0.0;
  PeriodicAxis periodic;  // pairs across it are found through the nearest image
  std::size_t builds = 0;
  std::size_t bonds_lost_to_stretch = 0;  // bonded pairs that left the list (gap > skin)

  std::size_t size() const { return pi.size(); }
  // Largest particle displacement since the last build.
  double max_displacement(const std::vector<Vec3>& x) const;
  // Builds the list for p. prev_of_new[k] is the index particle k had when the
  // list was last built (or -1 for a new particle); history is carried through it.
  void build(const ParticleStore& p, const std::vector<Index>& prev_of_new);
  // A cell-order permutation of p (for locality): new k holds old order[k].
  std::vector<Index> spatial_order(const ParticleStore& p) const;
};

// All pairs within r_i + r_j + skin by brute force, for tests.
std::vector<std::pair<Index, Index>> brute_force_pairs(const ParticleStore& p, double skin,
                                                       const PeriodicAxis& periodic = {});

}  // namespace terron
