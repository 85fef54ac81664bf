// The pair-law kernels of the pair forces (world/forces.cpp, pass 2): the law
// of contact/law.hpp on every interacting pair, instantiated for the scene's
// combination of sub-models and picked once per step. Where the model is one
// that contact/law_batch.hpp covers, four pairs go through the law at once
// (the same bits as one at a time: tests/test_contact_law.cpp).
#pragma once
#include <vector>

#include "broadphase/neighbour_list.hpp"
#include "contact/contact_model.hpp"
#include "contact/material.hpp"
#include "particles/particle_store.hpp"

namespace terron {

struct PairKernelArgs {
  const ParticleStore& p;
  NeighbourList& nl;
  const std::vector<Index>& active;
  const std::vector<PairConstants>& table;
  std::size_t nmat;
  NormalModel normal;
  bool reform;
  bool unloaded;
  double dt;
  std::vector<Vec3>& F;
  std::vector<Vec3>& Ti;
  std::vector<Vec3>& Tj;
};

// Returns the largest overlap relative to the smaller radius; writes each
// pair's force on i and the torques on i and j into F, Ti, Tj (by position in
// `active`) and updates the pairs' history.
using PairKernelFn = double (*)(PairKernelArgs&);

// lanes: use the four-lane law where it covers the model (false: always one pair
// at a time; for tests and benchmarks, the same bits).
PairKernelFn pick_pair_kernel(const ContactModel& m, bool lanes = true);

}  // namespace terron
