#include "io/scenario_checks.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/error.hpp"
#include "core/memory_guard.hpp"

namespace terron {

namespace {

// A region as a z interval and a footprint in x-y (a rectangle or a disc).
struct Footprint {
  bool disc = false;
  double x0 = 0, x1 = 0, y0 = 0, y1 = 0;  // rectangle
  double cx = 0, cy = 0, r = 0;           // disc
  double z0 = 0, z1 = 0;
};

Footprint footprint(const RegionSpec& g) {
  Footprint f;
  if (g.type == "box") {
    f.x0 = g.min.x(), f.x1 = g.max.x(), f.y0 = g.min.y(), f.y1 = g.max.y();
    f.z0 = g.min.z(), f.z1 = g.max.z();
  } else {
    f.disc = true;
    f.cx = g.centre.x(), f.cy = g.centre.y(), f.r = g.radius;
    f.z0 = g.centre.z(), f.z1 = g.centre.z() + g.height;
  }
  return f;
}

// Touching regions are fine: lattice sites keep radius_max inside their region.
bool overlap(const Footprint& a, const Footprint& b) {
  if (!(a.z0 < b.z1 && b.z0 < a.z1)) return false;
  if (a.disc && b.disc) return std::hypot(a.cx - b.cx, a.cy - b.cy) < a.r + b.r;
  if (!a.disc && !b.disc) return a.x0 < b.x1 && b.x0 < a.x1 && a.y0 < b.y1 && b.y0 < a.y1;
  const Footprint& d = a.disc ? a : b;
  const Footprint& q = a.disc ? b : a;
  const double dx = std::max({q.x0 - d.cx, 0.0, d.cx - q.x1});
  const double dy = std::max({q.y0 - d.cy, 0.0, d.cy - q.y1});
  return std::hypot(dx, dy) < d.r;
}

}  // namespace

void check_generators(StrictTable& top, std::vector<StrictTable>& tables,
                      const std::vector<GeneratorSpec>& generators) {
  if (generators.empty())
    top.fail("generate",
             "at least one [[generate]] entry is needed (without particles there is nothing to "
             "simulate)");
  double total = 0;
  std::size_t largest = 0;
  for (std::size_t k = 0; k < generators.size(); ++k) {
    total += double(generators[k].count);
    if (generators[k].count > generators[largest].count) largest = k;
  }
  if (const std::string why = memory_refusal(total); !why.empty())
    tables[largest].fail("count", why + "; lower the count");
  for (std::size_t a = 0; a < generators.size(); ++a)
    for (std::size_t b = 0; b < a; ++b)
      if (overlap(footprint(generators[a].region), footprint(generators[b].region)))
        tables[a].fail("region", "overlaps the region of the [[generate]] entry at line " +
                                     std::to_string(generators[b].line) +
                                     ": particles would be seeded inside each other; make the "
                                     "regions disjoint");
}

void check_output_intervals(const Scenario& s, double dt) {
  if (!(s.total_duration() / dt <= kMaxSteps)) {
    std::ostringstream os;
    os << s.path << ": [[stages]] durations add up to " << s.total_duration() << " s, "
       << s.total_duration() / dt << " time steps of " << dt << " s; allowed: at most " << kMaxSteps
       << " steps";
    throw Error(os.str());
  }
  const std::pair<const char*, double> intervals[] = {
      {"vtk_interval", s.output.vtk_interval},
      {"history_interval", s.output.history_interval},
      {"checkpoint_interval", s.output.checkpoint_interval}};
  for (const auto& [key, v] : intervals)
    if (v > 0 && v < dt) {
      std::ostringstream os;
      os << s.path << ": [output] " << key << " = " << v << " s is shorter than the time step, "
         << dt << " s: it would write a file at every step; allowed: 0 (default) or at least " << dt
         << " s";
      throw Error(os.str());
    }
}

}  // namespace terron
