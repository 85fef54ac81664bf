#include "calibrate/lab_cases.hpp"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "calibrate/case_team.hpp"
#include "core/error.hpp"
#include "core/hash.hpp"
#include "io/checked_file.hpp"
#include "io/result_json.hpp"
#include "lab/specimen_cache.hpp"
#include "run/runner.hpp"

namespace fs = std::filesystem;

namespace terron {

namespace {

nlohmann::json to_json(const LabCaseResult& r) {
  return {{"model_version", r.model_version},
          {"peak", r.peak},
          {"peak_passed", r.peak_passed},
          {"residual", r.residual},
          {"strain_at_peak", r.strain_at_peak},
          {"youngs_modulus", r.youngs_modulus},
          {"normal_stress_mean", r.normal_stress_mean},
          {"normal_pressure_max_deviation", r.normal_pressure_max_deviation},
          {"inertial_number", r.inertial_number},
          {"kinetic_to_elastic_max", r.kinetic_to_elastic_max},
          {"wall_seconds", r.wall_seconds},
          {"curve", r.curve}};
}

// False when the entry is of another model version or damaged (it is then run
// again, not trusted).
bool from_json(const nlohmann::json& j, LabCaseResult& r, int model_version) {
  try {
    // The version is in the file name's hash too; this guards against an
    // entry copied or renamed from an older cache.
    if (j.at("model_version").get<int>() != model_version) return false;
    r.model_version = model_version;
    r.peak = j.at("peak");
    r.peak_passed = j.at("peak_passed");
    r.residual = j.at("residual");
    r.strain_at_peak = j.at("strain_at_peak");
    r.youngs_modulus = j.at("youngs_modulus");
    r.normal_stress_mean = j.at("normal_stress_mean");
    r.normal_pressure_max_deviation = j.at("normal_pressure_max_deviation");
    r.inertial_number = j.at("inertial_number");
    r.kinetic_to_elastic_max = j.at("kinetic_to_elastic_max");
    r.wall_seconds = j.at("wall_seconds");
    r.curve = j.at("curve").get<std::vector<std::array<double, 4>>>();
  } catch (const std::exception&) {
    return false;
  }
  return true;
}

bool from_json(const fs::path& file, LabCaseResult& r, int model_version) {
  std::ifstream in(file);
  if (!in) return false;
  try {
    nlohmann::json j;
    in >> j;
    return from_json(j, r, model_version);
  } catch (const std::exception&) {
    return false;  // a damaged entry is run again, not trusted
  }
}

LabCaseResult run_one(const LabCase& c, const LabCaseSetup& s) {
  const bool shear = c.kind == LabCase::Kind::shear;
  const std::size_t k = std::size_t(c.replicate);
  const World* specimen = shear ? s.shear_specimens.at(k) : s.compression_specimens.at(k);
  if (!specimen) throw Error("internal error: " + c.label + ": its specimen was never made");
  World w = *specimen;
  Material& soil = w.materials[0];
  soil.friction_angle_deg = c.micro_friction_deg;
  soil.cohesion = c.micro_cohesion;
  soil.tensile_strength = c.tensile_strength;
  if (c.youngs_modulus > 0) soil.youngs_modulus = c.youngs_modulus;
  w.prepare();
  // Stiffer contacts than the specimen's need a shorter step.
  const SpecimenSpec& sp = shear ? s.shear_specs.at(k) : s.compression_specs.at(k);
  w.dt = std::min(w.dt, sp.time_step_fraction * w.critical_time_step());
  LabCaseResult r;
  r.model_version = lab_case_model_version(c.kind);
  if (shear) {
    DirectShearSpec d = s.shear;
    d.normal_pressure = c.normal_pressure;
    const DirectShearResult x = run_direct_shear(std::move(w), sp.diameter, sp.height, d);
    r.peak = x.peak_shear_stress;
    r.residual = x.residual_shear_stress;
    r.strain_at_peak = x.displacement_at_peak;
    r.normal_stress_mean = x.normal_stress_mean;
    r.normal_pressure_max_deviation = x.normal_pressure_max_deviation;
    r.inertial_number = x.inertial_number;
    r.kinetic_to_elastic_max = x.kinetic_to_elastic_max;
    r.wall_seconds = x.wall_seconds;
    for (const auto& p : x.curve)
      r.curve.push_back({p.displacement, p.shear_stress, p.normal_stress, p.platen_rise});
  } else {
    const CompressionResult x =
        run_unconfined_compression(std::move(w), sp.diameter, s.compression);
    r.peak = x.ucs;
    r.peak_passed = x.peak_passed;
    r.strain_at_peak = x.strain_at_peak;
    r.youngs_modulus = x.youngs_modulus;
    r.inertial_number = x.inertial_number;
    r.kinetic_to_elastic_max = x.kinetic_to_elastic_max;
    r.wall_seconds = x.wall_seconds;
    for (const auto& p : x.curve) r.curve.push_back({p.strain, p.stress, double(p.bonds), 0.0});
  }
  return r;
}

// A shear case keeps its whole curve, and its peak is taken from the curve
// here rather than kept: a cached case then serves any peak window. The
// peak's normal stress is the mean over the same window (both on the overlap).
void take_shear_peak(LabCaseResult& r, double window) {
  std::vector<double> x, tau, sigma;
  for (const auto& p : r.curve) x.push_back(p[0]), tau.push_back(p[1]), sigma.push_back(p[2]);
  const WindowPeak peak = peak_of_window_means(x, tau, window);
  r.peak = peak.value;
  r.strain_at_peak = peak.centre;
  r.normal_stress_at_peak = mean_over(sigma, peak);
  r.peak_passed = true;
}

// Rank r's share of the cases to run: every size-th one from the r-th, so the
// shear and compression cases (listed in runs) spread evenly.
std::vector<std::size_t> share_of(const std::vector<std::size_t>& todo, int rank, int size) {
  std::vector<std::size_t> mine;
  for (std::size_t i = std::size_t(rank); i < todo.size(); i += std::size_t(size))
    mine.push_back(todo[i]);
  return mine;
}

std::string kpa(double p) {
  std::ostringstream os;
  os << p * 1e-3 << "kPa";
  return os.str();
}

}  // namespace

LabCase make_lab_case(LabCase::Kind kind, double phi_mu, BondStrength bond, double pressure,
                      double E, const std::string& stage) {
  LabCase c;
  c.kind = kind;
  c.micro_friction_deg = phi_mu;
  c.micro_cohesion = bond.c_mu;
  c.tensile_strength = bond.t;
  c.youngs_modulus = E;
  c.normal_pressure = kind == LabCase::Kind::shear ? pressure : 0.0;
  std::ostringstream os;
  os << stage << (kind == LabCase::Kind::shear ? " shear" : " compression") << " phi_mu " << phi_mu
     << " deg c_mu " << kpa(bond.c_mu) << " t " << kpa(bond.t);
  if (kind == LabCase::Kind::shear) os << " at " << kpa(pressure);
  c.label = os.str();
  return c;
}

std::string lab_case_hash(const LabCase& c, const LabCaseSetup& s) {
  std::ostringstream os;
  os.precision(17);
  const bool shear = c.kind == LabCase::Kind::shear;
  os << "terron case " << lab_case_model_version(c.kind) << ' ' << (shear ? "shear" : "compression")
     << ' ' << c.micro_friction_deg << ' ' << c.micro_cohesion << ' ' << c.tensile_strength << ' '
     << c.youngs_modulus << ' ' << c.normal_pressure << '\n';
  if (shear) {
    const DirectShearSpec& d = s.shear;
    os << specimen_hash(s.shear_specs.at(std::size_t(c.replicate))) << ' ' << d.shear_velocity
       << ' ' << d.shear_distance << ' ' << d.consolidation_max_time << ' ' << d.servo_gain << ' '
       << d.servo_integral_gain << ' ' << d.servo_max_speed << ' ' << d.record_every << '\n';
  } else {
    const CompressionSpec& u = s.compression;
    os << specimen_hash(s.compression_specs.at(std::size_t(c.replicate))) << ' '
       << u.platen_velocity << ' ' << u.final_strain << ' ' << u.stop_below_fraction_of_peak << ' '
       << u.record_every_strain << ' ' << u.stop_after_strain << '\n';
    // From version 5 on: what decides where the UCS is, and how far a test may run.
    os << u.peak_drop << ' ' << u.max_strain << ' ' << u.failure_broken_bonds << '\n';
  }
  const std::string text = os.str();
  Fnv1a h;
  h.bytes(text.data(), text.size());
  return rs_hash_hex(h.h);
}

namespace {

using SpecimenOrder = std::vector<std::pair<bool, std::size_t>>;  // (shear?, seed offset)

// Loads or makes the specimens of tasks `which` side by side, one core each.
void make_specimen_tasks(const SpecimenOrder& order, const std::vector<std::size_t>& which,
                         const LabCaseSetup& setup, const std::string& cache_dir, int jobs,
                         ReplicateSpecimens& out, std::vector<SpecimenReport>& reports,
                         std::vector<char>& reused) {
  std::vector<std::string> errors(order.size());
  std::atomic<std::size_t> next{0};
  auto work = [&] {
    omp_set_num_threads(1);
    for (std::size_t i; (i = next++) < which.size();) {
      const std::size_t q = which[i], k = order[q].second;
      const bool shear = order[q].first;
      bool r = false;
      try {
        World w = load_or_make_specimen(shear ? setup.shear_specs[k] : setup.compression_specs[k],
                                        cache_dir, reports[q], &r);
        (shear ? out.shear : out.compression).at(k) = std::move(w);  // inserted before
      } catch (const std::exception& e) {
        errors[q] = e.what();
      }
      reused[q] = r;
    }
  };
  const int cores = team::cores_per_rank();
  const int n = std::max(1, std::min<int>(jobs > 0 ? jobs : cores, int(which.size())));
  std::vector<std::thread> pool;
  for (int t = 1; t < n; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  for (const auto& e : errors)
    if (!e.empty()) throw Error(e);
}

// Over MPI: each rank makes its share into the shared cache, then every rank
// loads them all from it, so all ranks hold the same specimens. `reused` at
// rank 0 says, as in a serial run, which ones this job found already made.
void make_specimens_over_ranks(const SpecimenOrder& order, const std::vector<std::size_t>& all,
                               const LabCaseSetup& setup, const std::string& cache_dir, int jobs,
                               ReplicateSpecimens& out, std::vector<SpecimenReport>& reports,
                               std::vector<char>& reused) {
  if (cache_dir.empty()) throw Error("specimens over MPI ranks need a cache folder to share");
  const std::vector<std::size_t> mine = share_of(all, team::rank(), team::size());
  std::string error, found;
  try {
    make_specimen_tasks(order, mine, setup, cache_dir, jobs, out, reports, reused);
    for (std::size_t q : mine) found += reused[q] ? '1' : '0';
  } catch (const std::exception& e) {
    error = "rank " + std::to_string(team::rank()) + ": " + e.what();
  }
  // Every rank learns whether all could make theirs (rank 0's verdict).
  const std::vector<std::string> errors = team::gather(error), founds = team::gather(found);
  std::string verdict;
  for (const std::string& e : errors)
    if (verdict.empty() && !e.empty()) verdict = e;
  verdict = team::broadcast(verdict);
  if (!verdict.empty()) {
    if (team::is_root()) throw Error(verdict);
    throw TeamStopped(verdict);
  }
  make_specimen_tasks(order, all, setup, cache_dir, jobs, out, reports, reused);
  for (std::size_t r = 0; r < founds.size(); ++r) {
    const std::vector<std::size_t> theirs = share_of(all, int(r), team::size());
    for (std::size_t i = 0; i < theirs.size(); ++i) reused[theirs[i]] = founds[r].at(i) == '1';
  }
}

}  // namespace

void make_replicate_specimens(const SpecimenSpec& shear_spec, const SpecimenSpec& comp_spec,
                              const std::vector<std::size_t>& shear,
                              const std::vector<std::size_t>& compression,
                              const std::string& cache_dir, int jobs, ReplicateSpecimens& out,
                              LabCaseSetup& setup) {
  out = ReplicateSpecimens();
  out.shear_spec = shear_spec, out.compression_spec = comp_spec;
  out.cache_dir = cache_dir, out.jobs = jobs;
  setup.specimen_store = &out;
  setup.shear_specs.clear(), setup.compression_specs.clear();
  setup.shear_specimens.clear(), setup.compression_specimens.clear();
  add_replicate_specimens(shear, compression, setup);
}

void make_replicate_specimens(const SpecimenSpec& shear_spec, const SpecimenSpec& comp_spec,
                              int shear_replicates, int compression_replicates,
                              const std::string& cache_dir, int jobs, ReplicateSpecimens& out,
                              LabCaseSetup& setup) {
  make_replicate_specimens(shear_spec, comp_spec, first_replicates(shear_replicates),
                           first_replicates(compression_replicates), cache_dir, jobs, out, setup);
}

std::vector<std::size_t> first_replicates(int n) {
  std::vector<std::size_t> k(std::size_t(std::max(1, n)));
  for (std::size_t i = 0; i < k.size(); ++i) k[i] = i;
  return k;
}

namespace {

// The replicates of `wanted` that `held` (null: not made) lacks, in order,
// once each; `held` and `specs` grow to cover them (specs: seed + k).
std::vector<std::size_t> missing_replicates(const std::vector<std::size_t>& wanted,
                                            std::vector<const World*>& held,
                                            std::vector<SpecimenSpec>& specs,
                                            const SpecimenSpec& base) {
  std::vector<std::size_t> missing;
  for (std::size_t k : wanted) {
    while (specs.size() <= k) {
      specs.push_back(base);
      specs.back().seed += std::uint64_t(specs.size() - 1);
      held.push_back(nullptr);
    }
    if (!held[k] && std::find(missing.begin(), missing.end(), k) == missing.end())
      missing.push_back(k);
  }
  return missing;
}

}  // namespace

void add_replicate_specimens(const std::vector<std::size_t>& shear,
                             const std::vector<std::size_t>& compression, LabCaseSetup& setup) {
  if (!setup.specimen_store) throw Error("internal error: no specimen store to add specimens to");
  ReplicateSpecimens& out = *setup.specimen_store;
  const std::vector<std::size_t> ms = missing_replicates(shear, setup.shear_specimens,
                                                         setup.shear_specs, out.shear_spec),
                                 mc = missing_replicates(compression, setup.compression_specimens,
                                                         setup.compression_specs,
                                                         out.compression_spec);
  // The threads below fill these in place (a map's elements stay where they
  // are as it grows; inserting them first keeps the threads from inserting).
  for (std::size_t k : ms) out.shear[k];
  for (std::size_t k : mc) out.compression[k];
  // The specimens are independent: made side by side, one core each. Tasks
  // alternate shear and compression while both last, so a first call's task
  // 0 is the first shear specimen and task 1 the first compression one.
  std::vector<std::pair<bool, std::size_t>> order;  // (shear?, replicate)
  for (std::size_t i = 0; i < std::max(ms.size(), mc.size()); ++i) {
    if (i < ms.size()) order.push_back({true, ms[i]});
    if (i < mc.size()) order.push_back({false, mc[i]});
  }
  const std::size_t tasks = order.size();
  std::vector<SpecimenReport> reports(tasks);
  std::vector<char> reused(tasks, 0);
  std::vector<std::size_t> all(tasks);
  for (std::size_t q = 0; q < tasks; ++q) all[q] = q;
  if (team::size() > 1) {
    make_specimens_over_ranks(order, all, setup, out.cache_dir, out.jobs, out, reports, reused);
  } else {
    make_specimen_tasks(order, all, setup, out.cache_dir, out.jobs, out, reports, reused);
  }
  for (std::size_t q = 0; q < tasks; ++q) {
    const auto [is_shear, k] = order[q];
    (is_shear ? setup.shear_specimens : setup.compression_specimens)[k] =
        &(is_shear ? out.shear : out.compression).at(k);
    if (k != 0) continue;  // the reports are of the first seed
    (is_shear ? out.shear_report : out.compression_report) = reports[q];
    (is_shear ? out.shear_reused : out.compression_reused) = reused[q];
  }
}

void provide_specimens_for(const std::vector<LabCase>& cases, LabCaseSetup& setup) {
  std::vector<std::size_t> shear, compression;
  auto held = [](const std::vector<const World*>& v, std::size_t k) {
    return k < v.size() && v[k] != nullptr;
  };
  for (const LabCase& c : cases) {
    const std::size_t k = std::size_t(c.replicate);
    const bool is_shear = c.kind == LabCase::Kind::shear;
    if (held(is_shear ? setup.shear_specimens : setup.compression_specimens, k)) continue;
    std::vector<std::size_t>& want = is_shear ? shear : compression;
    if (std::find(want.begin(), want.end(), k) == want.end()) want.push_back(k);
  }
  if (shear.empty() && compression.empty()) return;
  if (!setup.specimen_store)
    throw Error("internal error: the cases ask for " + std::to_string(shear.size()) +
                " shear and " + std::to_string(compression.size()) +
                " compression specimens the setup does not hold, and it has no store to make them");
  if (!setup.quiet)
    std::fprintf(stderr,
                 "terron: calibrate: making %zu more shear and %zu more compression specimens\n",
                 shear.size(), compression.size());
  if (team::size() > 1)
    team::broadcast(
        nlohmann::json({{"specimens", {{"shear", shear}, {"compression", compression}}}}).dump());
  add_replicate_specimens(shear, compression, setup);
}

std::vector<LabCase> verification_cases(double phi_mu, BondStrength shear, BondStrength compression,
                                        const std::vector<double>& pressures, double E,
                                        const std::string& stage, int shear_replicates,
                                        int compression_replicates) {
  std::vector<LabCase> cases;
  for (int k = 0; k < shear_replicates; ++k)
    for (double p : pressures) {
      cases.push_back(make_lab_case(LabCase::Kind::shear, phi_mu, shear, p, E, stage));
      cases.back().replicate = k;
    }
  for (int k = 0; k < compression_replicates; ++k) {
    cases.push_back(make_lab_case(LabCase::Kind::compression, phi_mu, compression, 0, E, stage));
    cases.back().replicate = k;
  }
  return cases;
}

VerificationResults split_verification(const std::vector<LabCaseResult>& r, std::size_t pressures,
                                       int shear_replicates, int compression_replicates) {
  const std::size_t ns = std::size_t(shear_replicates), nc = std::size_t(compression_replicates);
  if (r.size() != ns * pressures + nc)
    throw Error("verification: " + std::to_string(r.size()) + " results for " +
                std::to_string(ns * pressures + nc) + " cases");
  VerificationResults v;
  v.peaks.resize(ns);
  v.sigma.resize(ns);
  for (std::size_t k = 0; k < ns; ++k)
    for (std::size_t q = 0; q < pressures; ++q) {
      v.peaks[k].push_back(r[k * pressures + q].peak);
      v.sigma[k].push_back(r[k * pressures + q].normal_stress_at_peak);
    }
  for (std::size_t k = 0; k < nc; ++k) {
    v.ucs.push_back(r[ns * pressures + k].peak);
    v.moduli.push_back(r[ns * pressures + k].youngs_modulus);
    v.ucs_passed.push_back(r[ns * pressures + k].peak_passed);
  }
  return v;
}

namespace {

// Runs cases[k] for each k of `mine` on this rank's cores, `jobs` at once,
// keeping each result in the cache as it finishes; fills out[k] (whose hash
// is set). Returns the first error ("" when every case ran).
std::string run_here(const std::vector<LabCase>& cases, const std::vector<std::size_t>& mine,
                     const LabCaseSetup& s, std::vector<LabCaseResult>& out) {
  if (mine.empty()) return "";
  if (!s.cache_dir.empty()) fs::create_directories(s.cache_dir);
  const int cores = team::cores_per_rank();
  const int jobs = std::max(1, std::min<int>(s.jobs > 0 ? s.jobs : cores, int(mine.size())));
  const int threads_per_case = std::max(1, cores / jobs);
  const std::string who =
      team::size() > 1 ? "terron: rank " + std::to_string(team::rank()) + ": " : "terron: ";
  std::atomic<std::size_t> next{0};
  std::mutex mu;
  std::size_t done = 0;
  std::string first_error;
  const auto t0 = std::chrono::steady_clock::now();
  auto worker = [&] {
    omp_set_num_threads(threads_per_case);
    for (;;) {
      const std::size_t i = next++;
      if (i >= mine.size()) return;
      const std::size_t k = mine[i];
      LabCaseResult r;
      try {
        r = run_one(cases[k], s);
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(mu);
        if (first_error.empty()) first_error = cases[k].label + ": " + e.what();
        next = mine.size();  // stop handing out cases
        return;
      }
      r.hash = out[k].hash;
      if (!s.cache_dir.empty()) {
        // Atomic: a case file is either whole or absent. A failure here must
        // not escape the thread (that would terminate the program).
        try {
          const fs::path f = fs::path(s.cache_dir) / (r.hash + ".json");
          write_file_atomically(f, checked_result_json(to_json(r), f.string()).dump() + "\n");
        } catch (const std::exception& e) {
          std::lock_guard<std::mutex> lock(mu);
          if (first_error.empty())
            first_error = cases[k].label + ": cannot keep the result: " + e.what();
          next = mine.size();
          return;
        }
      }
      std::lock_guard<std::mutex> lock(mu);
      out[k] = std::move(r);
      ++done;
      if (!s.quiet) {
        const double el =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const double left = el / double(done) * double(mine.size() - done);
        std::fprintf(stderr, "%scase %zu/%zu done (%s, %.0f s); %.0f s elapsed, ~%.0f s left\n",
                     who.c_str(), done, mine.size(), cases[k].label.c_str(), out[k].wall_seconds,
                     el, left);
      }
    }
  };
  std::vector<std::thread> pool;
  for (int j = 0; j < jobs; ++j) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  return first_error;
}

nlohmann::json case_to_json(const LabCase& c) {
  return {{"shear", c.kind == LabCase::Kind::shear}, {"phi_mu", c.micro_friction_deg},
          {"c_mu", c.micro_cohesion},  {"t", c.tensile_strength},
          {"E", c.youngs_modulus},     {"p", c.normal_pressure},
          {"replicate", c.replicate},  {"label", c.label}};
}

LabCase case_from_json(const nlohmann::json& j) {
  LabCase c;
  c.kind = j.at("shear").get<bool>() ? LabCase::Kind::shear : LabCase::Kind::compression;
  c.micro_friction_deg = j.at("phi_mu");
  c.micro_cohesion = j.at("c_mu");
  c.tensile_strength = j.at("t");
  c.youngs_modulus = j.at("E");
  c.normal_pressure = j.at("p");
  c.replicate = j.at("replicate");
  c.label = j.at("label");
  return c;
}

// What a rank sends back: its results by case index, or its error.
std::string results_text(const std::vector<LabCaseResult>& out,
                         const std::vector<std::size_t>& mine, const std::string& error) {
  nlohmann::json j = {{"error", error}, {"results", nlohmann::json::array()}};
  if (error.empty())
    for (std::size_t k : mine) j["results"].push_back({{"index", k}, {"result", to_json(out[k])}});
  return j.dump();
}

// Rank 0: hands each rank its share (the cases, what to run, their hashes),
// runs its own, and collects the others' results into `out`.
std::string run_over_ranks(const std::vector<LabCase>& cases, const std::vector<std::size_t>& todo,
                           const LabCaseSetup& s, std::vector<LabCaseResult>& out) {
  nlohmann::json batch = {{"cases", nlohmann::json::array()}, {"todo", todo},
                          {"hashes", nlohmann::json::array()}};
  for (std::size_t k = 0; k < cases.size(); ++k) {
    batch["cases"].push_back(case_to_json(cases[k]));
    batch["hashes"].push_back(out[k].hash);
  }
  team::broadcast(batch.dump());
  std::string error = run_here(cases, share_of(todo, 0, team::size()), s, out);
  const std::vector<std::string> replies = team::gather(results_text(out, {}, error));
  for (std::size_t r = 1; r < replies.size(); ++r) {
    const nlohmann::json j = nlohmann::json::parse(replies[r]);
    if (error.empty() && !j.at("error").get<std::string>().empty())
      error = "rank " + std::to_string(r) + ": " + j.at("error").get<std::string>();
    for (const auto& e : j.at("results")) {
      const std::size_t k = e.at("index");
      const std::string hash = out.at(k).hash;
      if (!from_json(e.at("result"), out[k], lab_case_model_version(cases.at(k).kind)))
        throw Error("rank " + std::to_string(r) + " sent a result of another model version");
      out[k].hash = hash;
    }
  }
  return error;
}

}  // namespace

std::vector<LabCaseResult> run_lab_cases(const std::vector<LabCase>& cases, const LabCaseSetup& s) {
  std::vector<LabCaseResult> out(cases.size());
  std::vector<std::size_t> todo;
  for (std::size_t k = 0; k < cases.size(); ++k) {
    out[k].hash = lab_case_hash(cases[k], s);
    if (!s.cache_dir.empty() && from_json(fs::path(s.cache_dir) / (out[k].hash + ".json"), out[k],
                                          lab_case_model_version(cases[k].kind)))
      out[k].reused = true;
    else
      todo.push_back(k);
  }
  if (!todo.empty()) {
    const std::string error =
        team::size() > 1 ? run_over_ranks(cases, todo, s, out) : run_here(cases, todo, s, out);
    if (!error.empty()) throw Error("calibration case failed: " + error);
  }
  for (std::size_t k = 0; k < cases.size(); ++k)
    if (cases[k].kind == LabCase::Kind::shear) take_shear_peak(out[k], s.shear.peak_window);
  return out;
}

void serve_lab_cases(LabCaseSetup& s) {
  for (;;) {
    const nlohmann::json batch = nlohmann::json::parse(team::broadcast(""));
    if (batch.contains("end")) return;
    if (batch.contains("specimens")) {  // rank 0's provide_specimens_for
      const nlohmann::json& m = batch["specimens"];
      add_replicate_specimens(m.at("shear").get<std::vector<std::size_t>>(),
                              m.at("compression").get<std::vector<std::size_t>>(), s);
      continue;
    }
    std::vector<LabCase> cases;
    for (const auto& c : batch.at("cases")) cases.push_back(case_from_json(c));
    const std::vector<std::size_t> todo = batch.at("todo");
    std::vector<LabCaseResult> out(cases.size());
    const std::vector<std::size_t> mine = share_of(todo, team::rank(), team::size());
    std::string error;
    for (std::size_t k : mine) {
      out[k].hash = lab_case_hash(cases[k], s);
      // The hash covers the specimen and every setting: a rank whose setup
      // differs from rank 0's would compute other cases under its names.
      if (error.empty() && out[k].hash != batch.at("hashes").at(k).get<std::string>())
        error = cases[k].label + ": this rank's specimen or settings differ from rank 0's";
    }
    if (error.empty()) error = run_here(cases, mine, s, out);
    team::gather(results_text(out, mine, error));
  }
}

void end_lab_case_service() {
  if (team::is_root() && team::size() > 1) team::broadcast(R"({"end": true})");
}

}  // namespace terron
