// The tool phases of World::step: prescribed motion, the candidate search at neighbour-list
// rebuilds, and the contact forces between particles and tool meshes.
//
// Contacts use the same law as particle-wall contacts (tools are infinitely heavy partners,
// A_int = pi r^2, D_eq = r, the tool's material as the interface) with the velocity of the
// mesh at the contact point. The geometry and law run in parallel over contiguous slabs of
// candidates; forces are then scattered in candidate order, one thread, so the sums on
// particles and tools are bitwise the same for any thread count.
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "contact/interface.hpp"
#include "contact/surface_dispatch.hpp"
#include "core/parallel.hpp"
#include "world/world.hpp"

namespace terron {

namespace {

// Per candidate, the geometry and law cost about as much as a few dozen pair contacts, so a
// parallel region pays off at far fewer items than kParallelMin.
constexpr std::int64_t kToolParallelMin = 256;

struct ToolKernelArgs {
  const ParticleStore& p;
  const Tool& tool;
  const PairConstants* table;  // particle material x wall material
  std::size_t nmat;
  NormalModel normal;
  double dt;
  std::vector<std::vector<ToolContactOut>>& out;  // one per thread, in slab order
};

template <DampingModel D, TangentialModel T, CohesionModel C, RollingModel R>
void tool_kernel(ToolKernelArgs& a) {
  const ParticleStore& p = a.p;
  const Tool& tool = a.tool;
  const ToolShape& shape = *tool.shape;
  const std::int64_t n = std::int64_t(tool.cand.size());
  parallel_slabs(n, kToolParallelMin, [&](int th, int nth) {
    const std::int64_t lo = n * th / nth, hi = n * (th + 1) / nth;
    std::vector<ToolContactOut>& out = a.out[th];
    out.clear();
    thread_local std::vector<MeshContact> mc;
    for (std::int64_t q = lo; q < hi; ++q) {
      const Index i = tool.cand[q];
      const double r = p.r[i];
      mc.clear();
      sphere_mesh_contacts(shape.mesh(), *shape.topo, tool.pose.to_body(p.x[i]), r,
                           tool.cand_tris.data() + tool.tri_start[q],
                           std::size_t(tool.tri_start[q + 1] - tool.tri_start[q]), mc);
      const std::size_t first = out.size();
      for (const MeshContact& c : mc) {
        // One contact per smooth patch is the rule; should a sphere still touch one patch
        // twice (a concave fold within the crease angle), the second keeps its own spring.
        std::uint64_t key = c.patch_key;
        for (std::size_t k = first; k < out.size(); ++k)
          if (out[k].key == key) key = c.feature_key;
        Vec3 shear = Vec3::Zero();
        std::uint8_t flags = 0;
        for (Index h = tool.hist_start[q]; h < tool.hist_start[q + 1]; ++h)
          if (tool.hist_key[h] == key) {
            shear = tool.hist_shear[h];
            flags = tool.hist_flags[h] & kTouching;  // tools never bond
            break;
          }
        const PairConstants& pc = a.table[p.material[i] * a.nmat + tool.material];
        const Vec3 xc = tool.pose.to_world(c.point);
        const double arm = r - c.overlap;  // centre to the contact point
        ContactInput in;
        in.n = -tool.pose.dir_to_world(c.normal);  // from the particle toward the tool
        in.delta = c.overlap;
        in.vc = p.v[i] + (arm * p.w[i]).cross(in.n) - tool.point_velocity(xc);
        // The spring is attached to the tool, as it is to a wall: it turns with the tool.
        in.spin_n = tool.angular_velocity.dot(in.n);
        in.w_rel = p.w[i] - tool.angular_velocity;
        in.area = surface_interface_area(r);
        in.kn = surface_normal_stiffness(pc, a.normal, r);
        in.m_eff = p.inv_m[i] > 0 ? p.m[i] : 0.0;
        in.r_eff = r;
        ContactOutput o;
        if (!evaluate_contact < D, T, C == CohesionModel::bond ? CohesionModel::none : C,
            R > (in, pc, a.dt, shear, flags, 0.0, o))
          continue;  // not reached: the geometry keeps only contacts with overlap > 0
        ToolContactOut t;
        t.q = Index(q);
        t.key = key;
        t.shear = shear;
        t.flags = flags | kTouching;
        t.force = o.force;
        t.torque = arm * o.torque_i_per_arm + o.rolling_torque;
        t.rolling = o.rolling_torque;
        t.point = xc;
        t.energy_n = 0.5 * in.kn * in.delta * in.delta;
        const double ks = pc.ks_ratio * in.kn;
        t.energy_t = ks > 0 ? 0.5 * shear.squaredNorm() / ks : 0.0;
        out.push_back(t);
      }
    }
  });
}

using ToolKernelFn = void (*)(ToolKernelArgs&);

template <DampingModel D, TangentialModel T, CohesionModel C, RollingModel R>
struct ToolKernel {
  static constexpr auto run = &tool_kernel<D, T, C, R>;
};

}  // namespace

void World::move_tools() {
  for (Tool& t : tools) t.advance(time, dt);
}

double World::tool_max_displacement() const {
  double m = 0.0;
  for (const Tool& t : tools) m = std::max(m, t.displacement_since_build());
  return m;
}

void World::build_tool_candidates(const std::vector<Index>& new_of_prev) {
  if (tools.empty()) return;
  const auto t0 = std::chrono::steady_clock::now();
  const double skin = nl.skin;
  std::vector<Index> slot(p.size(), -1), tris;
  for (Tool& tool : tools) {
    // Where each particle's old history sits in the old candidate list.
    std::fill(slot.begin(), slot.end(), -1);
    for (std::size_t q = 0; q < tool.cand.size(); ++q) {
      const Index old = tool.cand[q];
      if (std::size_t(old) < new_of_prev.size() && new_of_prev[old] >= 0)
        slot[new_of_prev[old]] = Index(q);
    }
    Tool next;
    next.tri_start = {0};
    next.hist_start = {0};
    // The box test is exact (a triangle within r + skin of x needs x within r + skin of the
    // mesh's box) and skips the search for the bulk of a bed far from the tool.
    const Aabb box = tool.world_bounds();
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double reach = p.r[i] + skin;
      if (((box.min.array() - reach) > p.x[i].array()).any() ||
          ((box.max.array() + reach) < p.x[i].array()).any())
        continue;
      tris.clear();
      tool.shape->search->candidates_world(tool.pose, p.x[i], reach, tris);
      if (tris.empty()) continue;
      next.cand.push_back(Index(i));
      next.cand_tris.insert(next.cand_tris.end(), tris.begin(), tris.end());
      next.tri_start.push_back(Index(next.cand_tris.size()));
      if (const Index q = slot[i]; q >= 0) {
        for (Index h = tool.hist_start[q]; h < tool.hist_start[q + 1]; ++h) {
          next.hist_key.push_back(tool.hist_key[h]);
          next.hist_shear.push_back(tool.hist_shear[h]);
          next.hist_flags.push_back(tool.hist_flags[h]);
        }
      }
      next.hist_start.push_back(Index(next.hist_key.size()));
    }
    tool.cand.swap(next.cand);
    tool.tri_start.swap(next.tri_start);
    tool.cand_tris.swap(next.cand_tris);
    tool.hist_start.swap(next.hist_start);
    tool.hist_key.swap(next.hist_key);
    tool.hist_shear.swap(next.hist_shear);
    tool.hist_flags.swap(next.hist_flags);
    tool.orientation_at_build = tool.orientation;
    tool.reference_at_build = tool.reference;
  }
  tool_search_seconds +=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void World::compute_tool_forces() {
  if (tools.empty()) return;
  const auto t0 = std::chrono::steady_clock::now();
  const int nth = omp_get_max_threads();
  if (int(tool_scratch_.size()) < nth) tool_scratch_.resize(nth);
  const ToolKernelFn fn = pick_surface_kernel<ToolKernelFn, ToolKernel>(model);
  for (Tool& tool : tools) {
    ToolKernelArgs args{p,  tool,         pw_table_.data(), materials.size(), model.normal,
                        dt, tool_scratch_};
    for (auto& s : tool_scratch_) s.clear();
    fn(args);
    // Serial scatter in candidate order; the new history replaces the old one (contacts
    // that were lost this step drop out of it, as a wall clears theirs).
    tool.force.setZero();
    tool.torque.setZero();
    tool.energy_normal = tool.energy_tangential = 0.0;
    ToolForceProfile& prof = tool.profile;
    for (Vec3& f : prof.force) f.setZero();
    std::size_t count = 0;
    for (const auto& s : tool_scratch_) count += s.size();
    std::vector<Index> hist_start(tool.cand.size() + 1, 0);
    tool.hist_key.resize(count);
    tool.hist_shear.resize(count);
    tool.hist_flags.resize(count);
    std::size_t k = 0;
    for (const auto& s : tool_scratch_)
      for (const ToolContactOut& c : s) {
        const Index i = tool.cand[c.q];
        p.f[i] += c.force;
        p.t[i] += c.torque;
        tool.force -= c.force;
        tool.torque -= (c.point - tool.reference).cross(c.force) + c.rolling;
        if (!prof.force.empty()) {
          const double s = (tool.pose.to_body(c.point) - prof.origin).dot(prof.axis) / prof.bin;
          const double last = double(prof.force.size() - 1);
          prof.force[std::size_t(std::clamp(std::floor(s), 0.0, last))] -= c.force;
        }
        tool.energy_normal += c.energy_n;
        tool.energy_tangential += c.energy_t;
        ++hist_start[c.q + 1];
        tool.hist_key[k] = c.key;
        tool.hist_shear[k] = c.shear;
        tool.hist_flags[k] = c.flags;
        ++k;
      }
    for (std::size_t q = 0; q < tool.cand.size(); ++q) hist_start[q + 1] += hist_start[q];
    tool.hist_start.swap(hist_start);
    tool.contacts = count;
  }
  tool_force_seconds +=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  timer.stop(Phase::wall_forces);
}

}  // namespace terron
