#include "particles/particle_store.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace terron {

void ParticleStore::add(std::uint32_t pid, const Vec3& pos, double radius, double density,
                        std::uint16_t mat) {
  const double mass = density * 4.0 / 3.0 * M_PI * radius * radius * radius;
  id.push_back(pid);
  x.push_back(pos);
  v.push_back(Vec3::Zero());
  w.push_back(Vec3::Zero());
  f.push_back(Vec3::Zero());
  t.push_back(Vec3::Zero());
  r.push_back(radius);
  m.push_back(mass);
  inv_m.push_back(1.0 / mass);
  inv_I.push_back(1.0 / (0.4 * mass * radius * radius));
  material.push_back(mat);
  mobility.push_back(Mobility::free);
}

void ParticleStore::set_mobility(std::size_t i, Mobility mob) {
  mobility[i] = mob;
  if (mob == Mobility::fixed) {
    inv_m[i] = 0.0;
    inv_I[i] = 0.0;
    v[i].setZero();
    w[i].setZero();
  } else {
    inv_m[i] = 1.0 / m[i];
    inv_I[i] = 1.0 / (0.4 * m[i] * r[i] * r[i]);
  }
}

template <class T>
static void apply_order(std::vector<T>& a, const std::vector<Index>& order) {
  std::vector<T> b(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) b[k] = a[order[k]];
  a.swap(b);
}

void ParticleStore::permute(const std::vector<Index>& order) {
  apply_order(id, order);
  apply_order(x, order);
  apply_order(v, order);
  apply_order(w, order);
  apply_order(f, order);
  apply_order(t, order);
  apply_order(r, order);
  apply_order(m, order);
  apply_order(inv_m, order);
  apply_order(inv_I, order);
  apply_order(material, order);
  apply_order(mobility, order);
}

void ParticleStore::compact(const std::vector<char>& keep) {
  std::vector<Index> order;
  for (std::size_t i = 0; i < size(); ++i)
    if (keep[i]) order.push_back(static_cast<Index>(i));
  permute(order);
}

double ParticleStore::min_radius() const {
  return r.empty() ? 0.0 : *std::min_element(r.begin(), r.end());
}
double ParticleStore::max_radius() const {
  return r.empty() ? 0.0 : *std::max_element(r.begin(), r.end());
}
double ParticleStore::min_mass() const {
  return m.empty() ? 0.0 : *std::min_element(m.begin(), m.end());
}

}  // namespace terron
