// The pair-law kernels of the pair forces (world/forces.cpp, pass 2): the law
// of contact/law.hpp on every interacting pair, instantiated for the scene's
// combination of sub-models and picked once per step. Where the model is one
// that contact/law_batch.hpp covers, kLanes pairs (eight with AVX-512, else four)
// go through the law at once (the same bits as one at a time:
// tests/test_law_lanes.cpp, tests/test_determinism.cpp).
#pragma once
#include <vector>

#include "broadphase/neighbour_list.hpp"
#include "contact/contact_model.hpp"
#include "contact/law_batch.hpp"
#include "contact/material.hpp"
#include "particles/particle_store.hpp"

namespace terron {

// A particle's fields that the lane kernel reads, in one aligned block of 16
// doubles (two cache lines): a batch loads each of its particles' records as
// whole vectors and transposes them into lanes (contact/law_batch.hpp
// transpose_lanes), where a load a field and lane cost a quarter of the
// compression lab case's time (BENCHMARKS.md). The world writes them in the
// step's first half kick, where the values are at hand (a pass of its own cost
// 5 % of that case), and again where a neighbour build moved them; only for
// scenes small enough that they stay in cache (World::pair_records_up_to).
constexpr std::size_t kPairRecordsUpTo = 8192;  // World::pair_records_up_to (1 MiB of records)
struct alignas(64) PairRecord {
  enum Field { x, y, z, r, vx, vy, vz, inv_m, wx, wy, wz, m, material, count = 16 };
  double at[count];
};

inline void write_pair_record(const ParticleStore& p, std::size_t i, PairRecord& rec) {
  double* o = rec.at;
  o[PairRecord::x] = p.x[i].x(), o[PairRecord::y] = p.x[i].y(), o[PairRecord::z] = p.x[i].z();
  o[PairRecord::r] = p.r[i];
  o[PairRecord::vx] = p.v[i].x(), o[PairRecord::vy] = p.v[i].y(), o[PairRecord::vz] = p.v[i].z();
  o[PairRecord::inv_m] = p.inv_m[i];
  o[PairRecord::wx] = p.w[i].x(), o[PairRecord::wy] = p.w[i].y(), o[PairRecord::wz] = p.w[i].z();
  o[PairRecord::m] = p.m[i];
  o[PairRecord::material] = double(p.material[i]);
  // The padding is never read into a result: left as the buffer's resize made it.
}
// Fields block kLanes .. (block + 1) kLanes - 1 of the records of particles
// at[0..kLanes), lane by lane: rows[f] is field block kLanes + f of each lane's
// particle. One vector load a record, transposed in registers.
inline void record_block_lanes(const std::vector<PairRecord>& records, const Index* at, int block,
                               Lanes* rows) {
  static_assert(PairRecord::count % kLanes == 0, "whole blocks of lanes");
  for (int l = 0; l < kLanes; ++l)
    __builtin_memcpy(&rows[l], records[at[l]].at + block * kLanes, sizeof(Lanes));
  transpose_lanes(rows);
}

// Every particle's record, sized to the store.
void write_pair_records(const ParticleStore& p, std::vector<PairRecord>& records);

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
  // Of every particle, current; null: the lane kernel reads the store's arrays.
  const std::vector<PairRecord>* records = nullptr;
  // Where not null, a kernel that runs on one thread may add each pair's force and
  // torques onto the particles' sums itself, in list order, and set `scattered`.
  std::vector<Vec3>* f = nullptr;
  std::vector<Vec3>* t = nullptr;
  bool scattered = false;
};

// Returns the largest overlap relative to the smaller radius; writes each
// pair's force on i and the torques on i and j into F, Ti, Tj (by position in
// `active`) and updates the pairs' history.
using PairKernelFn = double (*)(PairKernelArgs&);

// lanes: use the lane law where it covers the model (false: always one pair
// at a time; for tests and benchmarks, the same bits).
PairKernelFn pick_pair_kernel(const ContactModel& m, bool lanes = true);
// Whether the lane kernel covers the model (else lanes or not, one pair at a time).
bool lane_kernel_covers(const ContactModel& m);

}  // namespace terron
