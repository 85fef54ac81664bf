// terron run FILE for a tillage file: the bin (made once, kept in
// <out>/../beds), the pass, and what it writes.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/error.hpp"
#include "io/checked_file.hpp"
#include "io/result_json.hpp"
#include "io/vtk_writer.hpp"
#include "tillage/draft_profile.hpp"
#include "tillage/failure_zone.hpp"
#include "tillage/mean_over_beds.hpp"
#include "tillage/tillage_pass.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace terron {

namespace {

json wedge_json(const WedgeResult& r) {
  return {{"draft_N", r.draft},
          {"vertical_N", r.vertical},
          {"failure_angle_deg", r.failure_angle_deg},
          {"rupture_distance_m", r.rupture_distance},
          {"N_gamma", r.N_gamma},
          {"N_c", r.N_c},
          {"N_ca", r.N_ca},
          {"N_q", r.N_q},
          {"N_a", r.N_a}};
}

void write_forces(const fs::path& file, const TillageResult& r) {
  std::ostringstream o;
  o << "time_s,distance_m,draft_N,vertical_N,side_N,torque_x_Nm,torque_y_Nm,torque_z_Nm,contacts\n";
  for (const auto& f : r.forces)
    o << f.time << "," << f.distance << "," << f.draft << "," << f.vertical << "," << f.side << ","
      << f.torque.x() << "," << f.torque.y() << "," << f.torque.z() << "," << f.contacts << "\n";
  write_file_atomically(file, o.str());
}

void write_furrow(const fs::path& file, const TillageResult& r) {
  std::ostringstream f;
  f << "y_m,surface_before_m,surface_after_m\n";
  for (const auto& q : r.furrow) f << q[0] << "," << q[1] << "," << q[2] << "\n";
  write_file_atomically(file, f.str());
}

void write_profile(const fs::path& file, const TillageResult& r) {
  std::ostringstream f;
  f << "height_from_m,height_to_m,draft_N,vertical_N,side_N\n";
  for (std::size_t k = 0; k < r.profile.size(); ++k)
    // The first bin reaches down to the tool's lowest point (a raked plate's heel).
    f << (k == 0 ? r.cutting_edge_depth - r.lowest_point_depth : double(k) * r.profile_bin) << ","
      << double(k + 1) * r.profile_bin << "," << r.profile[k][0] << "," << r.profile[k][1] << ","
      << r.profile[k][2] << "\n";
  write_file_atomically(file, f.str());
}

// Where the draft acts: the share within one grain diameter (two bins) of the cutting edge,
// and above the soil's surface (the soil heaped on the face).
json profile_json(const TillageResult& r) {
  const DraftProfileShares s = draft_profile_shares(r.profile, r.profile_bin, r.cutting_edge_depth);
  return {{"file", "profile.csv"},
          {"bin_m", r.profile_bin},
          {"draft_within_one_grain_diameter_of_edge_share", s.at_edge},
          {"draft_above_surface_share", s.above_surface},
          {"note",
           "the steady window's mean force by the contact point's height above the "
           "cutting edge; bins of one grain radius, the first also holding what acts "
           "below the edge; a bin counts as above the surface when it starts at or "
           "above the working depth"}};
}

// Draft against speed: the same bed passed at each speed of the study.
using SpeedRuns = std::vector<std::pair<double, TillageResult>>;

// The pass at the file's speed on one further bed of the same bin.
struct BedPass {
  std::uint64_t seed = 0;
  SoilBinReport bin;
  TillageResult pass;
};

struct Passes {
  TillageResult main;  // at the file's speed: forces, furrow and the summary's figures
  SpeedRuns by_speed;  // every pass, the main one included, in increasing speed
  std::vector<BedPass> further_beds;  // beds 2, 3, ... of [output] beds (seeds seed + 1, ...)
};

// The mean draft of the file's pass on every bed, the first bed's first.
std::vector<double> bed_drafts(const Passes& p) {
  std::vector<double> d{p.main.draft_mean};
  for (const BedPass& b : p.further_beds) d.push_back(b.pass.draft_mean);
  return d;
}

// The pass at the file's speed, then one more per other speed of the study, on the same bed.
Passes run_passes(const TillageSpec& spec, const World& w, const SoilBinReport& bin,
                  VtkSeriesWriter* vtk, bool quiet) {
  Passes p;
  p.main = run_tillage_pass(spec, w, bin, vtk, quiet);
  p.by_speed.push_back({spec.speed, p.main});
  const std::size_t passes = 1 + std::count_if(spec.speed_study.begin(), spec.speed_study.end(),
                                               [&](double v) { return v != spec.speed; });
  for (double v : spec.speed_study) {
    if (v == spec.speed) continue;
    if (!quiet)
      std::fprintf(stderr, "terron: speed study: pass at %g m/s (%zu of %zu)\n", v,
                   p.by_speed.size() + 1, passes);
    TillageSpec at = spec;
    at.speed = v;
    p.by_speed.push_back({v, run_tillage_pass(at, w, bin, nullptr, quiet)});
  }
  std::sort(p.by_speed.begin(), p.by_speed.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  return p;
}

// The pass at the file's speed on beds 2, 3, ... (seeds seed + 1, ...), each bed made or
// reused like the first (in the same folder, keyed by its seed), without VTK.
std::vector<BedPass> run_further_beds(const TillageSpec& spec, const fs::path& beds, bool quiet) {
  std::vector<BedPass> out;
  for (int k = 1; k < spec.beds; ++k) {
    TillageSpec at = spec;
    at.seed = spec.seed + std::uint64_t(k);
    at.progress = !quiet;
    if (!quiet)
      std::fprintf(stderr, "terron: bed %d of %d (seed %llu): preparing the soil bin\n", k + 1,
                   spec.beds, static_cast<unsigned long long>(at.seed));
    BedPass b;
    b.seed = at.seed;
    const World w = load_or_make_soil_bin(at, beds.string(), b.bin);
    b.pass = run_tillage_pass(at, w, b.bin, nullptr, quiet);
    out.push_back(std::move(b));
  }
  return out;
}

json soil_json(const TillageSpec& spec) {
  return {{"source", spec.soil.source},
          {"micro_friction_deg", spec.soil.particles.friction_angle_deg},
          {"micro_cohesion_Pa", spec.soil.particles.cohesion},
          {"macro_friction_angle_deg", spec.soil.macro_friction_angle_deg},
          {"macro_cohesion_Pa", spec.soil.macro_cohesion},
          {"macro_properties_are", spec.soil.macro_properties_are},
          {"calibration_status", spec.soil.calibration_status},
          {"adhesion_Pa", spec.soil.adhesion},
          {"soil_metal_friction_deg", spec.soil.soil_metal_friction_deg},
          {"radius_min_m", spec.soil.radius_min},
          {"radius_max_m", spec.soil.radius_max},
          {"scaling",
           "grain density scaled so that the bin has the wanted bulk density; "
           "strengths are stresses (c_mu A), kept as calibrated at the "
           "calibration's particle size"}};
}

json bin_json(const TillageSpec& spec, const SoilBinReport& bin, const TillageResult& r) {
  return {{"length_m", spec.bin_length},
          {"width_m", spec.bin_width},
          {"soil_depth_m", spec.soil_depth},
          {"surface_z_m", bin.surface_z},
          {"particles", bin.particles},
          {"porosity", bin.porosity},
          {"particle_density", bin.particle_density},
          {"bulk_density", bin.bulk_density},
          {"bonds", bin.bonds},
          {"sides", spec.periodic_sides       ? "periodic"
                    : spec.frictionless_sides ? "frictionless (plane strain)"
                                              : "rough"},
          {"reused", bin.reused},
          {"anchored_grains", r.anchored},
          {"anchored_note", "the bottom layer, held fixed: the ground below the bin"}};
}

json tool_json(const TillageSpec& spec, const TillageResult& r) {
  return {{"mesh", spec.mesh_path},
          {"kind", spec.tool_kind},
          {"rake_angle_deg", spec.rake_angle_deg},
          {"width_m", r.tool_width},
          {"working_depth_m", spec.working_depth},
          {"depth_at", spec.depth_at},
          {"cutting_edge_depth_m", r.cutting_edge_depth},
          {"lowest_point_depth_m", r.lowest_point_depth},
          {"speed_m_s", spec.speed},
          {"distance_m", spec.distance},
          {"grains_removed_at_start", r.removed_at_start}};
}

// A steady mean's standard error: null with the reason when the window holds
// too few samples, and whether the block averages reached their plateau.
void add_standard_error(json& j, const std::string& force, const BlockedMean& b) {
  const std::string key = force + "_standard_error_N";
  if (std::isfinite(b.standard_error)) {
    j[key] = b.standard_error;
  } else {
    j[key] = nullptr;
    j[key + "_undefined"] = "fewer than " + std::to_string(BlockedMean::kMinBlocks) +
                            " force samples in the steady window";
  }
  j[force + "_standard_error_converged"] = b.converged;
}

json dem_json(const TillageResult& r) {
  json j = {{"draft_mean_N", r.draft_mean},
          {"draft_std_N", r.draft_std},
          {"vertical_mean_N", r.vertical_mean},
          {"vertical_std_N", r.vertical_std},
          {"side_mean_N", r.side_mean},
          {"side_std_N", r.side_std},
          {"window_m", {r.window_from, r.window_to}},
          {"window_note", "steady state: mean over this range of travel"},
          {"disturbed_volume_m3", r.disturbed_volume},
          {"furrow_x_range_m", {r.furrow_from, r.furrow_to}}};
  if (!r.profile.empty()) j["draft_profile"] = profile_json(r);
  const HalvesCheck& h = r.draft_halves;
  auto finite_or_null = [](double x) { return std::isfinite(x) ? json(x) : json(nullptr); };
  j["draft_window_halves"] = {
      {"first_mean_N", h.first.mean},
      {"second_mean_N", h.second.mean},
      {"first_standard_error_N", finite_or_null(h.first.standard_error)},
      {"second_standard_error_N", finite_or_null(h.second.standard_error)},
      {"gap_standard_errors", h.known ? json(h.gap_sigmas) : json(nullptr)},
      {"steady", h.agree},
      {"rule",
       "steady when the window's two halves' mean drafts agree within 3 combined "
       "block-average standard errors; null gap: too few samples to tell"}};
  add_standard_error(j, "draft", r.draft_blocked);
  add_standard_error(j, "vertical", r.vertical_blocked);
  add_standard_error(j, "side", r.side_blocked);
  j["standard_error_method"] =
      "block averages of the steady window's samples (Flyvbjerg-Petersen): the largest "
      "sd/sqrt(blocks) over block sizes leaving >= 16 blocks; not converged: a lower bound "
      "(the window is shorter than the force's correlation)";
  j["std_note"] = "draft_std_N is the samples' spread, not the mean's error";
  return j;
}

// The analytical reference of the main pass, and of each speed.
void add_reference(json& j, const TillageSpec& spec, const TillageResult& r) {
  j["reference"] = wedge_json(r.reference);
  j["reference"]["model"] = spec.tool_kind == "tine"
                                ? "McKyes and Ali (1977) narrow tool, side crescents"
                                : "Reece's universal earthmoving equation, McKyes' planar wedge";
  // A ratio to a zero reference is undefined, not 0: null, and why.
  if (r.reference.draft > 0) {
    j["dem_over_reference"] = r.draft_mean / r.reference.draft;
  } else {
    j["dem_over_reference"] = nullptr;
    j["dem_over_reference_undefined"] = "the reference draft is 0 N";
  }
  if (spec.soil.bed_measured) {
    json& m = j["reference_measured_bed"];
    m = wedge_json(r.reference_measured_bed);
    m["friction_angle_deg"] = spec.soil.bed_friction_angle_deg;
    m["cohesion_Pa"] = spec.soil.bed_cohesion;
    m["measured_by"] = spec.soil.bed_measured_by;
    m["note"] = "the same reference for the bed's own macro properties, measured on its grains";
    if (r.reference_measured_bed.draft > 0)
      j["dem_over_reference_measured_bed"] = r.draft_mean / r.reference_measured_bed.draft;
  }
  json ref_by_speed = json::array();
  for (const auto& [v, ref] : r.reference_by_speed)
    ref_by_speed.push_back({{"speed_m_s", v}, {"draft_N", ref.draft}});
  j["reference_by_speed"] = ref_by_speed;
}

// The bin against the reference's failure zone at the end of the travel.
FailureZoneFit failure_zone_of(const TillageSpec& spec, const TillageResult& r) {
  return failure_zone_fit(spec.start_x + spec.distance, r.cutting_edge_depth,
                          r.reference.failure_angle_deg, spec.bin_length,
                          2.0 * spec.soil.radius_max);
}

json failure_zone_json(const TillageSpec& spec, const TillageResult& r) {
  const FailureZoneFit f = failure_zone_of(spec, r);
  return {{"rupture_reach_m", f.reach_m},
          {"limit_m", f.limit_m},
          {"holds", f.holds},
          {"note",
           "where the reference's rupture plane meets the surface (d cot beta ahead of the "
           "cutting edge) at the end of the travel, against the bin's end less one grain "
           "diameter"}};
}

json speed_study_json(const SpeedRuns& by_speed) {
  json study = json::array();
  for (const auto& [v, q] : by_speed) {
    json one = {{"speed_m_s", v},
                {"draft_mean_N", q.draft_mean},
                {"draft_std_N", q.draft_std},
                {"vertical_mean_N", q.vertical_mean},
                {"reference_draft_N", q.reference.draft},
                {"steps", q.steps},
                {"wall_seconds", q.wall_seconds}};
    add_standard_error(one, "draft", q.draft_blocked);  // as the main pass's: null says why
    study.push_back(one);
  }
  return study;
}

// The draft over the beds: each bed's pass, and their mean with the standard error and 90 %
// interval of their spread; the ratios to the first bed's references.
json beds_json(const TillageSpec& spec, const SoilBinReport& first_bin, const Passes& p) {
  json per = json::array();
  auto one = [&](std::uint64_t seed, const SoilBinReport& bin, const TillageResult& r) {
    json b = {{"seed", seed},
              {"particles", bin.particles},
              {"porosity", bin.porosity},
              {"bulk_density", bin.bulk_density},
              {"reused", bin.reused},
              {"draft_mean_N", r.draft_mean},
              {"steady", r.draft_halves.agree},
              {"wall_seconds", r.wall_seconds}};
    add_standard_error(b, "draft", r.draft_blocked);
    per.push_back(b);
  };
  one(spec.seed, first_bin, p.main);
  for (const BedPass& b : p.further_beds) one(b.seed, b.bin, b.pass);
  const MeanOverBeds m = mean_over_beds(bed_drafts(p));
  json j = {{"count", m.beds},
            {"draft_mean_N", m.mean},
            {"draft_standard_error_N", m.standard_error},
            {"draft_interval_90_N", {m.mean - m.half_width_90, m.mean + m.half_width_90}},
            {"per_bed", per},
            {"method",
             "mean of the beds' steady mean drafts; standard error sd / sqrt(beds) of those "
             "means (it holds the force's noise along the window and the packing's); 90 % "
             "interval mean +- t_95(beds - 1) standard errors"}};
  if (m.mean != 0) {
    j["draft_standard_error_share_of_mean"] = m.standard_error / std::abs(m.mean);
  } else {
    j["draft_standard_error_share_of_mean"] = nullptr;
    j["draft_standard_error_share_of_mean_undefined"] = "the mean draft is 0 N";
  }
  if (p.main.reference.draft > 0) j["dem_over_reference"] = m.mean / p.main.reference.draft;
  if (spec.soil.bed_measured && p.main.reference_measured_bed.draft > 0)
    j["dem_over_reference_measured_bed"] = m.mean / p.main.reference_measured_bed.draft;
  j["reference_note"] = "the ratios divide by the first bed's references (its bulk density)";
  return j;
}

// Everything summary.json holds after a finished pass (j has the run's identity already).
void add_finished_summary(json& j, const TillageSpec& spec, const SoilBinReport& bin,
                          const Passes& passes) {
  const TillageResult& r = passes.main;
  j["status"] = "finished";
  j["soil"] = soil_json(spec);
  j["bin"] = bin_json(spec, bin, r);
  j["tool"] = tool_json(spec, r);
  j["dem"] = dem_json(r);
  add_reference(j, spec, r);
  j["failure_zone"] = failure_zone_json(spec, r);
  if (passes.by_speed.size() > 1) j["speed_study"] = speed_study_json(passes.by_speed);
  if (!passes.further_beds.empty()) j["beds"] = beds_json(spec, bin, passes);
  j["shortcuts"] = {{"active_behind_m", spec.active_behind},
                    {"active_ahead_m", spec.active_ahead},
                    {"frozen_fraction_mean", r.frozen_fraction}};
  j["steps"] = r.steps;
  j["wall_seconds"] = r.wall_seconds;
  j["vtk"] = spec.vtk_every > 0 ? "vtk/" + spec.name + ".pvd" : "";
}

// The one-line result on stdout, and a line per speed of a study.
void warn_if_unsteady(const std::string& name, double speed, const TillageResult& q) {
  if (q.draft_halves.agree) return;
  std::fprintf(stderr,
               "terron: warning: %s at %.2f m/s: the draft is not steady over the window: %.1f N "
               "in its first half, %.1f N in its second (%.1f standard errors apart); its mean "
               "mixes two states (a pass with VTK frames shows the soil round the tool in "
               "failure.png)\n",
               name.c_str(), speed, q.draft_halves.first.mean, q.draft_halves.second.mean,
               q.draft_halves.gap_sigmas);
}

// The share of the draft at the cutting edge; a warning where it is most of it.
void print_where_the_draft_acts(const TillageSpec& spec, const TillageResult& r) {
  if (r.profile.empty()) return;
  const DraftProfileShares s = draft_profile_shares(r.profile, r.profile_bin, r.cutting_edge_depth);
  std::printf(
      "  where it acts: %.0f %% within one grain diameter of the cutting edge, %.0f %% "
      "above the soil's surface (profile.csv)\n",
      100.0 * s.at_edge, 100.0 * s.above_surface);
  if (s.at_edge > kEdgeDominatedShare)
    std::fprintf(stderr,
                 "terron: warning: %s: %.0f %% of the draft acts within one grain diameter of "
                 "the cutting edge, the force of the bonds breaking there (it follows their "
                 "tensile strength and cohesion), which the wedge model does not have: the "
                 "ratio to the wedge is not like for like (BENCHMARKS.md, \"A softening bond, "
                 "and the cutting edge's force\")\n",
                 spec.name.c_str(), 100.0 * s.at_edge);
}

// The mean over the beds, then each further bed's pass (the first bed's is the line above).
void print_beds(const TillageSpec& spec, const Passes& passes) {
  const TillageResult& r = passes.main;
  const MeanOverBeds m = mean_over_beds(bed_drafts(passes));
  std::printf(
      "  over %zu beds (seeds %llu-%llu): draft %.1f N, standard error %.1f (%.1f %% of the "
      "mean, from the beds' spread), 90 %% interval %.1f-%.1f N",
      m.beds, static_cast<unsigned long long>(spec.seed),
      static_cast<unsigned long long>(spec.seed + m.beds - 1), m.mean, m.standard_error,
      100.0 * m.standard_error / m.mean, m.mean - m.half_width_90, m.mean + m.half_width_90);
  if (r.reference.draft > 0) std::printf(" | ratio %.2f", m.mean / r.reference.draft);
  if (spec.soil.bed_measured && r.reference_measured_bed.draft > 0)
    std::printf(", %.2f for the bed's measured properties",
                m.mean / r.reference_measured_bed.draft);
  std::printf("\n");
  for (const BedPass& b : passes.further_beds)
    std::printf("    bed seed %llu: draft %.1f N, standard error %.1f, spread +- %.1f (DEM)\n",
                static_cast<unsigned long long>(b.seed), b.pass.draft_mean,
                b.pass.draft_blocked.standard_error, b.pass.draft_std);
}

void print_result(const TillageSpec& spec, const Passes& passes) {
  const TillageResult& r = passes.main;
  char ratio[32] = "-";
  if (r.reference.draft > 0)
    std::snprintf(ratio, sizeof ratio, "%.2f", r.draft_mean / r.reference.draft);
  char se[64] = "standard error undefined (too few samples)";
  if (std::isfinite(r.draft_blocked.standard_error))
    std::snprintf(se, sizeof se, "standard error %.1f%s", r.draft_blocked.standard_error,
                  r.draft_blocked.converged ? "" : " (a lower bound)");
  std::printf(
      "%s: draft %.1f N, %s, spread +- %.1f (DEM, mean over %.3f-%.3f m of travel) | "
      "%.1f N (%s) | ratio %s\n",
      spec.name.c_str(), r.draft_mean, se, r.draft_std, r.window_from, r.window_to,
      r.reference.draft, spec.tool_kind == "tine" ? "McKyes-Ali" : "McKyes wedge", ratio);
  if (spec.soil.bed_measured)
    std::printf("  for the bed's measured phi %.1f deg, c %.1f kPa: %.1f N (%s) | ratio %.2f\n",
                spec.soil.bed_friction_angle_deg, spec.soil.bed_cohesion * 1e-3,
                r.reference_measured_bed.draft,
                spec.tool_kind == "tine" ? "McKyes-Ali" : "McKyes wedge",
                r.draft_mean / r.reference_measured_bed.draft);
  print_where_the_draft_acts(spec, r);
  if (const FailureZoneFit f = failure_zone_of(spec, r); !f.holds)
    std::fprintf(stderr,
                 "terron: warning: %s: at the end of the travel the reference's rupture plane "
                 "meets the surface at x = %.3f m, beyond the bin's end less one grain (%.3f "
                 "m): the end wall holds up soil the reference lets fail; lengthen [bin] "
                 "length or shorten [tool] distance\n",
                 spec.name.c_str(), f.reach_m, f.limit_m);
  if (!passes.further_beds.empty()) print_beds(spec, passes);
  if (passes.by_speed.empty()) warn_if_unsteady(spec.name, spec.speed, r);
  for (const auto& [v, q] : passes.by_speed) warn_if_unsteady(spec.name, v, q);
  for (const BedPass& b : passes.further_beds) warn_if_unsteady(spec.name, spec.speed, b.pass);
  if (passes.by_speed.size() > 1)
    for (const auto& [v, q] : passes.by_speed)
      std::printf("  at %4.2f m/s: draft %.1f N, standard error %.1f, spread +- %.1f (DEM) | "
                  "%.1f N (reference)\n",
                  v, q.draft_mean, q.draft_blocked.standard_error, q.draft_std, q.reference.draft);
}

}  // namespace

int run_tillage_file(const std::string& path, const RunOptions& o) {
  const TillageSpec spec = read_tillage_file(path);
  const OutputFolders folders = check_output_folders(o, spec.name);
  const fs::path out = folders.final_dir, tmp = folders.work_dir;
  prepare_work_folder(folders);
  if (!o.quiet)
    std::fprintf(stderr, "terron: till %s: preparing the soil bin\n", spec.name.c_str());
  SoilBinReport bin;
  const fs::path beds = out.parent_path() / "beds";
  TillageSpec bin_spec = spec;
  bin_spec.progress = !o.quiet;
  const World w = load_or_make_soil_bin(bin_spec, beds.string(), bin);
  if (!o.quiet)
    std::fprintf(stderr,
                 "terron: bin %s: %zu grains, porosity %.3f, bulk density %.0f kg/m^3, surface "
                 "%.4f m\n",
                 bin.reused ? "reused" : "made", bin.particles, bin.porosity, bin.bulk_density,
                 bin.surface_z);
  VtkSeriesWriter vtk(tmp / "vtk", spec.name);
  json j;
  j["program"] = "terron";
  j["till"] = spec.name;
  j["file"] = path;
  Passes passes;
  try {
    passes = run_passes(spec, w, bin, spec.vtk_every > 0 ? &vtk : nullptr, o.quiet);
    passes.further_beds = run_further_beds(spec, beds, o.quiet);
  } catch (const InstabilityError& e) {
    j["status"] = "unstable";
    j["error"] = e.what();
    write_result_json(tmp / "summary.json", j);
    std::fprintf(stderr,
                 "terron: error: the pass went unstable: %s\n  (partial output in %s; the bin "
                 "checkpoint in %s is untouched)\n",
                 e.what(), tmp.string().c_str(), beds.string().c_str());
    return 3;
  }
  write_forces(tmp / "forces.csv", passes.main);
  write_furrow(tmp / "furrow.csv", passes.main);
  write_profile(tmp / "profile.csv", passes.main);
  add_finished_summary(j, spec, bin, passes);
  write_result_json(tmp / "summary.json", j);
  if (o.make_figures) o.make_figures(tmp, "plot_tillage.py", "the PNG plots");
  publish_output(folders);
  print_result(spec, passes);
  if (!o.quiet) std::fprintf(stderr, "terron: results in %s\n", out.string().c_str());
  return 0;
}

}  // namespace terron
