#include "io/checkpoint_check.hpp"

#include <cmath>
#include <sstream>

#include "core/error.hpp"

namespace terron {

namespace {

class Finite {
 public:
  explicit Finite(const std::string& path) : path_(path) {}
  void scalar(const std::string& what, double v, bool allow_inf = false) const {
    if (std::isnan(v) || (!allow_inf && std::isinf(v))) refuse(what, v);
  }
  void vec(const std::string& what, const Vec3& v) const {
    for (int c = 0; c < 3; ++c) scalar(what, v[c]);
  }
  void all(const std::string& what, const std::vector<double>& a) const {
    for (std::size_t i = 0; i < a.size(); ++i) scalar(what + "[" + std::to_string(i) + "]", a[i]);
  }
  void all(const std::string& what, const std::vector<Vec3>& a) const {
    for (std::size_t i = 0; i < a.size(); ++i) vec(what + "[" + std::to_string(i) + "]", a[i]);
  }

 private:
  [[noreturn]] void refuse(const std::string& what, double v) const {
    std::ostringstream os;
    os << "checkpoint '" << path_ << "': " << what << " is not a finite number (" << v
       << "): the file is damaged or was edited; it cannot be restarted from";
    throw Error(os.str());
  }
  const std::string& path_;
};

}  // namespace

void check_checkpoint_state(const std::string& path, const CheckpointState& s) {
  const Finite f(path);
  f.scalar("/world/dt", s.dt);
  if (!(s.dt > 0)) throw Error("checkpoint '" + path + "': /world/dt must be > 0");
  f.scalar("/world/time", s.time);
  f.vec("/world/gravity", s.gravity);
  const ParticleStore& p = s.p;
  f.all("/particles/x", p.x), f.all("/particles/v", p.v), f.all("/particles/w", p.w);
  f.all("/particles/f", p.f), f.all("/particles/t", p.t);
  f.all("/particles/r", p.r), f.all("/particles/m", p.m);
  f.all("/particles/inv_m", p.inv_m), f.all("/particles/inv_I", p.inv_I);
  for (std::size_t i = 0; i < p.r.size(); ++i)
    if (!(p.r[i] > 0 && p.m[i] > 0))
      throw Error("checkpoint '" + path + "': particle " + std::to_string(p.id[i]) +
                  " has a radius or mass that is not > 0");
  f.all("/neighbours/shear", s.nl.history.shear);
  f.all("/neighbours/delta0", s.nl.history.delta0);
  f.all("/neighbours/bond_damage", s.nl.history.bond_damage);
  f.all("/neighbours/x_ref", s.nl.x_ref);
  f.scalar("/neighbours/skin", s.nl.skin);
  for (const Wall& w : s.walls) {
    const std::string g = "wall '" + w.name + "' ";
    f.vec(g + "origin", w.origin), f.vec(g + "normal", w.normal), f.vec(g + "u_axis", w.u_axis);
    f.vec(g + "velocity", w.velocity), f.vec(g + "force", w.force);
    f.vec(g + "displacement_since_build", w.displacement_since_build);
    f.scalar(g + "radius", w.radius), f.scalar(g + "contact_stiffness", w.contact_stiffness);
    f.scalar(g + "contact_damping", w.contact_damping);
    // Unbounded planes and cylinders are infinite by design.
    f.scalar(g + "half_u", w.half_u, true), f.scalar(g + "half_v", w.half_v, true);
    f.scalar(g + "length", w.length, true);
    f.all(g + "shear", w.shear);
  }
  for (const Tool& t : s.tools) {
    const std::string g = "tool '" + t.name + "' ";
    f.vec(g + "reference", t.reference), f.vec(g + "velocity", t.velocity);
    f.vec(g + "angular_velocity", t.angular_velocity);
    f.vec(g + "force", t.force), f.vec(g + "torque", t.torque);
    f.vec(g + "reference_at_build", t.reference_at_build);
    for (int c = 0; c < 4; ++c) {
      f.scalar(g + "orientation", t.orientation.coeffs()[c]);
      f.scalar(g + "orientation_at_build", t.orientation_at_build.coeffs()[c]);
    }
    f.vec(g + "motion_velocity", t.motion.velocity);
    f.vec(g + "motion_angular_velocity", t.motion.angular_velocity);
    f.scalar(g + "motion_start_time", t.motion.start_time);
    f.vec(g + "motion_start_position", t.motion.start_position);
    f.all(g + "hist_shear", t.hist_shear);
  }
  for (std::size_t k = 0; k < s.servos.size(); ++k) {
    const Servo& v = s.servos[k];
    const std::string g = "servo " + std::to_string(k) + " ";
    f.scalar(g + "target_force", v.target_force), f.scalar(g + "gain", v.gain);
    f.scalar(g + "max_speed", v.max_speed), f.vec(g + "fixed_velocity", v.fixed_velocity);
    f.scalar(g + "error_sum", v.error_sum);
  }
  f.scalar("/run_state/stage_start_time", s.rs.stage_start_time);
  // Output times may lie past the end (next frame never due).
  f.scalar("/run_state/next_vtk_time", s.rs.next_vtk_time, true);
  f.scalar("/run_state/next_history_time", s.rs.next_history_time, true);
  f.scalar("/run_state/next_checkpoint_time", s.rs.next_checkpoint_time, true);
  if (s.rs.stage < 0) throw Error("checkpoint '" + path + "': /run_state/stage is negative");
}

}  // namespace terron
