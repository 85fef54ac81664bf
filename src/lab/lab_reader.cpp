#include "lab/lab_reader.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "core/memory_guard.hpp"
#include "core/number_text.hpp"
#include "io/scenario.hpp"

namespace terron {

namespace {

constexpr double kMaxLabSeconds = 1000.0;    // simulated time of one shear test
constexpr double kMinPlatenVelocity = 1e-5;  // m/s

}  // namespace

double positive_number(StrictTable& t, const std::string& key, double fallback, const char* unit) {
  const double v = t.number(key, fallback);
  if (!(v > 0)) t.fail(key, std::string("must be > 0 ") + unit);
  return v;
}

std::vector<double> positive_numbers(StrictTable& t, const toml::node_view<const toml::node>& node,
                                     const std::string& key, const char* unit, bool allow_zero) {
  const toml::array* arr = node[key].as_array();
  const std::string bound = allow_zero ? ">= 0 " : "> 0 ";
  if (!arr || arr->empty())
    t.fail(key, std::string("expected a non-empty array of numbers ") + bound + unit);
  t.touch(key);
  std::vector<double> out;
  for (const auto& e : *arr) {
    const auto v = e.value<double>();
    if (!v || !(e.is_floating_point() || e.is_integer()) || !std::isfinite(*v) ||
        !(allow_zero ? *v >= 0 : *v > 0))
      t.fail(key, "every entry must be a finite number " + bound + unit);
    out.push_back(*v);
  }
  return out;
}

SpecimenSpec read_specimen(StrictTable& sp, const std::vector<Material>& mats,
                           const ContactModel& model, std::uint64_t seed,
                           const SpecimenSize* preset) {
  SpecimenSpec s;
  s.seed = seed;
  s.model = model;
  auto material = [&](const std::string& key) {
    const std::string n = sp.string(key);
    for (const auto& m : mats)
      if (m.name == n) return m;
    sp.fail(key, "no [[materials]] entry has this name");
  };
  s.soil = material("soil");
  s.wall = material("wall");
  if (preset) {
    for (const char* key : {"diameter", "height", "radius_min", "radius_max"})
      if (sp.has(key))
        sp.fail(key, std::string("is set by ") + preset->set_by + ": remove it, or the fidelity");
    s.diameter = preset->diameter, s.height = preset->height;
    s.radius_min = preset->radius_min, s.radius_max = preset->radius_max;
  } else {
    s.diameter = positive_number(sp, "diameter", 0, "m");
    s.height = positive_number(sp, "height", 0, "m");
    s.radius_min = positive_number(sp, "radius_min", 0, "m");
    s.radius_max = positive_number(sp, "radius_max", 0, "m");
  }
  if (s.radius_max < s.radius_min) sp.fail("radius_max", "must be >= radius_min");
  if (s.diameter < 4 * s.radius_max)
    sp.fail("diameter", "must be at least 4 radius_max (two grains across)");
  s.seeds = sp.integer("seeds", 0);
  if (s.seeds < 0) sp.fail("seeds", "must be >= 0 (0: as many as the height needs)");
  const double volume = 0.25 * M_PI * s.diameter * s.diameter * s.height;
  const double grains =
      std::max(double(s.seeds), particles_in_volume(volume, s.radius_min, s.radius_max));
  if (const std::string why = memory_refusal(grains); !why.empty())
    sp.fail(s.seeds > 0 ? "seeds" : "radius_min",
            "a specimen " + number_text(s.diameter) + " m across and " + number_text(s.height) +
                " m high: " + why + "; use larger grains or a smaller specimen");
  s.settle_kinetic_ratio = positive_number(sp, "settle_kinetic_ratio", s.settle_kinetic_ratio, "");
  s.settle_max_time = positive_number(sp, "settle_max_time", s.settle_max_time, "s");
  s.local_damping = sp.number("local_damping", s.local_damping);
  if (!(s.local_damping >= 0 && s.local_damping < 1)) sp.fail("local_damping", "allowed: [0, 1)");
  s.deposition_friction_deg = sp.number("deposition_friction_deg", -1.0);
  if (sp.has("deposition_friction_deg") &&
      !(s.deposition_friction_deg >= 0 && valid_deposition_friction_deg(s.deposition_friction_deg)))
    sp.fail("deposition_friction_deg",
            std::string(kDepositionFrictionRange) + " (leave it out: the soil's)");
  s.precompression = sp.number("precompression", 0.0);
  if (!(s.precompression >= 0)) sp.fail("precompression", "must be >= 0 Pa");
  s.time_step_fraction = sp.number("safety_factor", s.time_step_fraction);
  if (!(s.time_step_fraction > 0 && s.time_step_fraction <= 1))
    sp.fail("safety_factor", "allowed: 0 < safety_factor <= 1");
  sp.finish();
  return s;
}

void read_direct_shear(StrictTable& d, DirectShearSpec& f) {
  f.shear_velocity = positive_number(d, "shear_velocity", f.shear_velocity, "m/s");
  f.shear_distance = positive_number(d, "shear_distance", f.shear_distance, "m");
  f.consolidation_max_time =
      positive_number(d, "consolidation_max_time", f.consolidation_max_time, "s");
  f.servo_gain = d.number("servo_gain", f.servo_gain);
  if (!(f.servo_gain > 0 && f.servo_gain < 1)) d.fail("servo_gain", "allowed: 0 < gain < 1");
  f.servo_integral_gain = d.number("servo_integral_gain", f.servo_integral_gain);
  if (!(f.servo_integral_gain >= 0 && f.servo_integral_gain < 0.01))
    d.fail("servo_integral_gain", "allowed: 0 <= integral gain < 0.01 (per step)");
  // A test that cannot end in any sensible time (the paper's 1.3 mm/s over
  // 20 mm is 15 s simulated, ~1e7 steps).
  if (!(f.shear_distance / f.shear_velocity <= kMaxLabSeconds))
    d.fail("shear_velocity", "shears " + number_text(f.shear_distance) + " m in " +
                                 number_text(f.shear_distance / f.shear_velocity) +
                                 " s simulated; allowed: at most " + number_text(kMaxLabSeconds) +
                                 " s");
  f.record_every = positive_number(d, "record_every", f.record_every, "m");
  f.peak_window = d.number("peak_window", f.peak_window);
  if (!(f.peak_window >= 0 && f.peak_window < f.shear_distance))
    d.fail("peak_window", "allowed: 0 <= peak_window < shear_distance (m)");
}

void read_compression(StrictTable& c, CompressionSpec& f) {
  f.platen_velocity = positive_number(c, "platen_velocity", f.platen_velocity, "m/s");
  f.final_strain = positive_number(c, "final_strain", f.final_strain, "");
  if (f.final_strain >= 1) c.fail("final_strain", "allowed: 0 < strain < 1");
  f.peak_drop = c.number("peak_drop", f.peak_drop);
  if (!(f.peak_drop > 0 && f.peak_drop < 1))
    c.fail("peak_drop", "allowed: 0 < peak_drop < 1 (the fall below the UCS that shows it passed)");
  f.failure_broken_bonds = c.number("failure_broken_bonds", f.failure_broken_bonds);
  if (!(f.failure_broken_bonds >= 0 && f.failure_broken_bonds < 0.5))
    c.fail("failure_broken_bonds",
           "allowed: 0 <= fraction < 0.5 (of the bonds, broken when the specimen has failed)");
  f.max_strain = c.number("max_strain", f.max_strain);
  if (!(f.max_strain == 0 || (f.max_strain >= f.final_strain && f.max_strain < 1)))
    c.fail("max_strain", "allowed: 0 (twice final_strain) or final_strain <= max_strain < 1");
  // The strain rate is what bounds the test's length (the height is the specimen's).
  if (!(f.platen_velocity >= kMinPlatenVelocity))
    c.fail("platen_velocity", "allowed: at least " + number_text(kMinPlatenVelocity) +
                                  " m/s (slower tests would not end in any sensible time)");
}

}  // namespace terron
