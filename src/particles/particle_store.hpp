// Structure-of-arrays store of spheres. Kept in spatial (cell) order by the
// neighbour list for cache locality; `id` is each particle's stable identity
// across those reorderings, used for output, checkpoints and diagnostics.
#pragma once
#include <vector>

#include "core/types.hpp"

namespace terron {

enum class Mobility : std::uint8_t { free = 0, fixed = 1 };

struct ParticleStore {
  std::vector<std::uint32_t> id;
  std::vector<Vec3> x;        // position [m]
  std::vector<Vec3> v;        // velocity [m/s]
  std::vector<Vec3> w;        // angular velocity [rad/s]
  std::vector<Vec3> f;        // force [N]
  std::vector<Vec3> t;        // torque [N m]
  std::vector<double> r;      // radius [m]
  std::vector<double> m;      // mass [kg]
  std::vector<double> inv_m;  // 1/m, 0 for fixed particles
  std::vector<double> inv_I;  // 1/(2/5 m r^2), 0 for fixed particles
  std::vector<std::uint16_t> material;
  std::vector<Mobility> mobility;

  std::size_t size() const { return x.size(); }
  void add(std::uint32_t pid, const Vec3& pos, double radius, double density, std::uint16_t mat);
  void set_mobility(std::size_t i, Mobility mob);
  // Applies a permutation: new index k holds old particle order[k].
  void permute(const std::vector<Index>& order);
  // Keeps particles whose keep[i] is true, preserving order.
  void compact(const std::vector<char>& keep);
  double min_radius() const;
  double max_radius() const;
  double min_mass() const;
};

}  // namespace terron
