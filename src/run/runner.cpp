#include "run/runner.hpp"

#include <omp.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "contact/registry.hpp"
#include "core/error.hpp"
#include "io/checked_file.hpp"
#include "io/checkpoint.hpp"
#include "io/history.hpp"
#include "io/history_resume.hpp"
#include "io/vtk_surfaces.hpp"
#include "io/vtk_writer.hpp"
#include "run/setup.hpp"

namespace fs = std::filesystem;

namespace terron {

namespace {
// Kinetic energy against the work to lift every particle by its radius:
// a dimensionless "at rest" measure that does not depend on the bed's size.
double kinetic_ratio_of(const World& w, bool with_spin) {
  double ke = 0, ref = 0;
  const double g = w.gravity.norm() > 0 ? w.gravity.norm() : 9.81;
  for (std::size_t i = 0; i < w.p.size(); ++i) {
    if (w.p.mobility[i] == Mobility::fixed) continue;
    const double translation = 0.5 * w.p.m[i] * w.p.v[i].squaredNorm();
    // Summed per particle before it joins ke: the order kinetic_ratio always had.
    ke += with_spin ? translation + 0.2 * w.p.m[i] * w.p.r[i] * w.p.r[i] * w.p.w[i].squaredNorm()
                    : translation;
    ref += w.p.m[i] * g * w.p.r[i];
  }
  return ref > 0 ? ke / ref : 0.0;
}
}  // namespace

double kinetic_ratio(const World& w) { return kinetic_ratio_of(w, true); }
double translational_kinetic_ratio(const World& w) { return kinetic_ratio_of(w, false); }

static Index wall_index(const World& w, const std::string& name) {
  for (std::size_t k = 0; k < w.walls.size(); ++k)
    if (w.walls[k].name == name) return Index(k);
  throw Error("no wall named '" + name + "'");
}

void apply_stage_start(const Scenario& s, std::size_t stage, World& w) {
  const StageSpec& st = s.stages[stage];
  w.local_damping = st.local_damping;
  for (std::size_t k = 0; k < w.walls.size(); ++k) {
    auto it = st.wall_velocity.find(w.walls[k].name);
    w.walls[k].velocity = it != st.wall_velocity.end() ? it->second : s.walls[k].velocity;
  }
  // A stage that names a tool starts a new motion for it from where it is now; a tool the
  // stage does not name keeps its motion (unlike walls, whose velocity falls back to the
  // [[walls]] value: a tool's path would otherwise restart from the run's beginning).
  for (Tool& tool : w.tools) {
    auto it = st.tool_motion.find(tool.name);
    if (it == st.tool_motion.end()) continue;
    const std::string where =
        s.path + ":" + std::to_string(it->second.line) + ": stage '" + st.name + "'";
    ToolMotion m = tool_motion_from(it->second);
    if (!m.waypoints.empty() && m.waypoints[0].t == 0.0 &&
        (m.waypoints[0].position - tool.reference).norm() > 1e-12)
      throw Error(where + ": the waypoint at t = 0 of tool '" + tool.name +
                  "' is not where its reference point is at the stage start; leave it out "
                  "(the path starts there) or make it that point");
    tool.set_motion(std::move(m), w.time);
    check_tool_speed(tool, tool.motion, w, where);
  }
  w.servos.clear();
  for (const ServoSpec& sp : st.servos) {
    Servo sv;
    sv.wall = wall_index(w, sp.wall);
    const Wall& wall = w.walls[sv.wall];
    if (!std::isnan(sp.pressure)) {
      const double area = wall.area();
      if (!std::isfinite(area))
        throw Error(s.path + ":" + std::to_string(st.line) + ": stage '" + st.name +
                    "': a servo with a pressure needs a finite wall (half_u, half_v) or a force");
      sv.target_force = sp.pressure * area;
    } else {
      sv.target_force = sp.force;
    }
    sv.gain = sp.gain;
    sv.max_speed = sp.max_speed;
    sv.fixed_velocity = sp.velocity;
    w.servos.push_back(sv);
  }
  bool rebuild = false;
  for (const auto& name : st.remove_walls) {
    Wall& wall = w.walls[wall_index(w, name)];
    wall.active = false;
    wall.force.setZero();
    rebuild = true;
  }
  if (!std::isnan(st.trim_above)) {
    std::vector<char> remove(w.p.size(), 0);
    for (std::size_t i = 0; i < w.p.size(); ++i) remove[i] = w.p.x[i].z() > st.trim_above;
    w.remove_particles(remove);
    rebuild = false;
  }
  if (rebuild) w.rebuild_neighbours();
  if (st.form_bonds) w.form_bonds();
}

bool stage_finished(const Scenario& s, const World& w, const RunState& rs) {
  const StageSpec& st = s.stages[rs.stage];
  const double elapsed = w.time - rs.stage_start_time;
  if (elapsed >= st.duration - 0.5 * w.dt) return true;
  if (!std::isnan(st.end_when_kinetic_ratio_below) && elapsed >= st.min_duration &&
      (w.step_count - rs.stage_start_step) % 100 == 0)
    return kinetic_ratio(w) < st.end_when_kinetic_ratio_below;
  return false;
}

std::vector<SurfaceFrame> wall_surfaces(const World& w) {
  std::vector<SurfaceFrame> out;
  Vec3 lo = Vec3::Constant(-0.05), hi = Vec3::Constant(0.05);
  if (w.p.size()) {
    lo = w.p.x[0];
    hi = w.p.x[0];
    for (const auto& x : w.p.x) lo = lo.cwiseMin(x), hi = hi.cwiseMax(x);
  }
  const Vec3 centre = 0.5 * (lo + hi);
  const double extent = std::max(0.6 * (hi - lo).maxCoeff(), 5 * w.p.max_radius());
  for (const auto& wall : w.walls) {
    if (!wall.active) continue;
    SurfaceFrame f;
    if (wall.shape == WallShape::plane) {
      // An infinite plane is drawn as a square around the particles.
      const bool finite = std::isfinite(wall.half_u);
      const Vec3 c = finite ? wall.origin
                            : Vec3(centre - (centre - wall.origin).dot(wall.normal) * wall.normal);
      Vec3 u = wall.u_axis - wall.u_axis.dot(wall.normal) * wall.normal;
      if (u.norm() < 1e-9) u = wall.normal.unitOrthogonal();
      f = plane_surface(wall.name, c, wall.normal, u.normalized(), finite ? wall.half_u : extent,
                        finite ? wall.half_v : extent);
    } else {
      const double len = std::isfinite(wall.length) ? wall.length : 2 * extent;
      f = cylinder_surface(wall.name, wall.origin, wall.normal, wall.radius, len);
    }
    f.force = wall.force;
    out.push_back(std::move(f));
  }
  // Tools: the triangles at the current pose, with the force of the particles on them.
  for (const Tool& tool : w.tools) {
    const TriangleMesh& mesh = tool.shape->mesh();
    std::vector<Vec3> x(mesh.vertices.size());
    for (std::size_t k = 0; k < x.size(); ++k) x[k] = tool.pose.to_world(mesh.vertices[k]);
    SurfaceFrame f = triangle_mesh_surface(tool.name, x, mesh.triangles);
    f.force = tool.force;
    out.push_back(std::move(f));
  }
  return out;
}

void write_vtk_frame(VtkSeriesWriter& vtk, const World& w) {
  const auto coord = w.coordination();
  const auto bonds = w.intact_bonds();
  ParticleFrame pf;
  pf.n = w.p.size();
  pf.id = w.p.id.data();
  pf.position = w.p.x.data();
  pf.radius = w.p.r.data();
  pf.velocity = w.p.v.data();
  pf.angular_velocity = w.p.w.data();
  pf.force = w.p.f.data();
  pf.coordination = coord.data();
  pf.intact_bonds = bonds.data();
  vtk.write_frame(w.time, pf, wall_surfaces(w));
}

std::string duration_text(double s) {
  std::ostringstream os;
  if (s >= 3600)
    os << int(s / 3600) << "h" << std::setw(2) << std::setfill('0') << int(s / 60) % 60 << "m";
  else if (s >= 60)
    os << int(s / 60) << "m" << std::setw(2) << std::setfill('0') << int(s) % 60 << "s";
  else
    os << std::fixed << std::setprecision(1) << s << "s";
  return os.str();
}

namespace {

nlohmann::json summary_json(const Scenario& s, const World& w, const RunState& rs,
                            const std::string& status, const std::string& message,
                            double wall_seconds, std::int64_t steps_run) {
  nlohmann::json j;
  j["program"] = "terron";
  j["status"] = status;
  if (!message.empty()) j["message"] = message;
  j["scenario"] = {
      {"name", s.name}, {"file", s.path}, {"hash", rs_hash_hex(s.hash)}, {"seed", s.seed}};
  j["contact_model"] = {{"normal", keyword_of(s.model, "normal")},
                        {"damping", keyword_of(s.model, "damping")},
                        {"tangential", keyword_of(s.model, "tangential")},
                        {"cohesion", keyword_of(s.model, "cohesion")},
                        {"rolling", keyword_of(s.model, "rolling")},
                        {"bond_distance_factor", s.model.bond_distance_factor},
                        {"bond_starts_unloaded", s.model.bond_starts_unloaded},
                        {"bond_reform", s.model.bond_reform}};
  j["state_hash"] = rs_hash_hex(w.state_hash());
  j["particles"] = w.p.size();
  j["time_s"] = w.time;
  j["steps"] = w.step_count;
  j["time_step_s"] = w.dt;
  j["critical_time_step_s"] = w.critical_time_step();
  j["stage_reached"] = rs.stage < std::int32_t(s.stages.size()) ? s.stages[rs.stage].name : "end";
  j["contacts"] = w.contact_count();
  j["bonds"] = w.bond_count();
  j["bonds_lost_to_stretch"] = w.nl.bonds_lost_to_stretch;
  j["kinetic_ratio"] = kinetic_ratio(w);
  const EnergyBreakdown e = w.energy();
  j["energy_J"] = {{"kinetic_translation", e.kinetic_translation},
                   {"kinetic_rotation", e.kinetic_rotation},
                   {"elastic_normal", e.elastic_normal},
                   {"elastic_tangential", e.elastic_tangential},
                   {"gravity_potential", e.gravity_potential}};
  j["wall_seconds"] = wall_seconds;
  j["threads"] = omp_get_max_threads();
  j["particle_steps_per_second"] =
      wall_seconds > 0 ? double(steps_run) * double(w.p.size()) / wall_seconds : 0.0;
  nlohmann::json phases;
  for (int k = 0; k < int(Phase::count); ++k) phases[phase_name(Phase(k))] = w.timer.seconds[k];
  j["phase_seconds"] = phases;
  nlohmann::json walls = nlohmann::json::array();
  for (const auto& wall : w.walls)
    walls.push_back({{"name", wall.name},
                     {"active", wall.active},
                     {"position_m", {wall.origin.x(), wall.origin.y(), wall.origin.z()}},
                     {"force_N", {wall.force.x(), wall.force.y(), wall.force.z()}}});
  j["walls"] = walls;
  nlohmann::json tools = nlohmann::json::array();
  for (const Tool& t : w.tools)
    tools.push_back({{"name", t.name},
                     {"reference_point_m", {t.reference.x(), t.reference.y(), t.reference.z()}},
                     {"force_N", {t.force.x(), t.force.y(), t.force.z()}},
                     {"torque_Nm", {t.torque.x(), t.torque.y(), t.torque.z()}},
                     {"contacts", t.contacts}});
  j["tools"] = tools;
  j["tool_search_seconds"] = w.tool_search_seconds;
  j["tool_force_seconds"] = w.tool_force_seconds;
  return j;
}

// Checked through the flush, the close and the rename (io/checked_file.hpp).
void write_text_atomically(const fs::path& path, const std::string& text) {
  write_file_atomically(path, text);
}

}  // namespace

std::string rs_hash_hex(std::uint64_t h) {
  std::ostringstream os;
  os << std::hex << std::setw(16) << std::setfill('0') << h;
  return os.str();
}

namespace {

// Where a resumed run stands against the run it continues: its history rows
// and VTK frames are taken over so the outputs read as one run.
struct Continuation {
  std::string checkpoint;  // empty: a fresh run
  fs::path source_dir;     // the checkpoint's folder (the interrupted run's outputs)
  bool same_folder = false;
  EarlierHistory history;
  std::int64_t step = 0;
  double time = 0;
};

Continuation find_continuation(const RunOptions& o, const OutputFolders& folders, const World& w) {
  Continuation c;
  if (o.restart.empty()) return c;
  c.checkpoint = o.restart;
  c.source_dir = fs::path(o.restart).parent_path();
  if (c.source_dir.empty()) c.source_dir = ".";
  std::error_code ec;
  c.same_folder = fs::equivalent(c.source_dir, folders.work_dir, ec);
  c.step = w.step_count;
  c.time = w.time;
  c.history = read_history_through_step((c.source_dir / "history.csv").string(),
                                        history_header(w), w.step_count);
  return c;
}

// summary.json's record of where a resumed run took over (null for a fresh run).
nlohmann::json restart_record(const Continuation& c) {
  if (c.checkpoint.empty()) return nullptr;
  nlohmann::json r = {{"checkpoint", c.checkpoint},
                      {"step", c.step},
                      {"time_s", c.time},
                      {"history_rows_continued", c.history.count}};
  if (!c.history.reason.empty()) {
    r["history_not_continued_because"] = c.history.reason;
    std::fprintf(stderr, "terron: warning: history.csv starts again at the restart: %s\n",
                 c.history.reason.c_str());
  }
  return r;
}

void continue_vtk(const Continuation& c, const RunState& rs, VtkSeriesWriter& vtk,
                  nlohmann::json& restart) {
  std::string why;
  const std::size_t taken =
      rs.vtk_frames > 0 ? vtk.continue_series(c.source_dir / "vtk", std::size_t(rs.vtk_frames), why)
                        : 0;
  restart["vtk_frames_continued"] = taken;
  if (rs.vtk_frames > 0 && taken == 0) {
    restart["vtk_not_continued_because"] = why;
    std::fprintf(stderr, "terron: warning: the VTK series starts again at the restart: %s\n",
                 why.c_str());
  }
}

}  // namespace

int run_scenario(const Scenario& s, const RunOptions& o) {
  const OutputFolders folders = check_output_folders(o, s.name);
  const fs::path out = folders.final_dir, tmp = folders.work_dir;

  World w;
  build_world(s, w);
  RunState rs;
  if (!o.restart.empty()) load_checkpoint(o.restart, w, rs, s.hash);
  // The interrupted run's history is read before its folder may be replaced.
  const Continuation resumed = find_continuation(o, folders, w);
  if (!resumed.same_folder) prepare_work_folder(folders);
  nlohmann::json restart = restart_record(resumed);

  HistoryWriter history((tmp / "history.csv").string(), w, resumed.history.rows);
  VtkSeriesWriter vtk(tmp / "vtk", s.name);
  if (!resumed.checkpoint.empty()) continue_vtk(resumed, rs, vtk, restart);
  const std::string checkpoint = (tmp / "checkpoint.h5").string();
  const double total = s.total_duration();
  const auto t0 = std::chrono::steady_clock::now();
  auto last_print = t0;
  const std::int64_t step0 = w.step_count;
  std::string status = "finished", message;
  int code = 0;
  auto write_summary = [&] {
    const double secs =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    nlohmann::json j = summary_json(s, w, rs, status, message, secs, w.step_count - step0);
    if (!restart.is_null()) j["restart"] = restart;
    write_text_atomically(tmp / "summary.json", j.dump(2) + "\n");
  };
  try {
    if (w.step_count == 0 && rs.vtk_frames == 0) {
      write_vtk_frame(vtk, w);
      rs.vtk_frames = 1;
      rs.next_vtk_time = s.output.vtk_interval;
    }
    for (; rs.stage < std::int32_t(s.stages.size()); ++rs.stage) {
      if (!rs.stage_actions_done) {
        apply_stage_start(s, std::size_t(rs.stage), w);
        rs.stage_actions_done = 1;
        rs.stage_start_time = w.time;
        rs.stage_start_step = w.step_count;
      }
      while (!stage_finished(s, w, rs)) {
        w.step();
        if (s.output.history_interval > 0 ? w.time >= rs.next_history_time - 0.5 * w.dt
                                          : w.step_count % 100 == 0) {
          history.write(w, rs.stage);
          rs.next_history_time += s.output.history_interval;
        }
        if (s.output.vtk_interval > 0 && w.time >= rs.next_vtk_time - 0.5 * w.dt) {
          write_vtk_frame(vtk, w);
          ++rs.vtk_frames;
          rs.next_vtk_time += s.output.vtk_interval;
        }
        if (s.output.checkpoint_interval > 0 &&
            w.time >= rs.next_checkpoint_time + s.output.checkpoint_interval - 0.5 * w.dt) {
          rs.next_checkpoint_time += s.output.checkpoint_interval;
          history.flush();  // the rows up to the checkpoint survive a kill after it
          save_checkpoint(checkpoint, w, rs, s.hash);
        }
        if (o.stop_after >= 0 && w.time >= o.stop_after - 0.5 * w.dt) {
          history.flush();
          save_checkpoint(checkpoint, w, rs, s.hash);
          status = "interrupted";
          write_summary();
          return 4;
        }
        const auto now = std::chrono::steady_clock::now();
        if (!o.quiet && now - last_print > std::chrono::seconds(2)) {
          last_print = now;
          const double secs = std::chrono::duration<double>(now - t0).count();
          const double rate = double(w.step_count - step0) / secs;
          const double frac = total > 0 ? std::min(w.time / total, 1.0) : 0.0;
          const double left = rate > 0 ? (total - w.time) / w.dt / rate : 0.0;
          std::fprintf(stderr,
                       "terron: %5.1f%% | stage %d/%zu '%s' | t = %.4g s | %.0f steps/s | %.3g "
                       "particle-steps/s | %s left (at most)\n",
                       100 * frac, rs.stage + 1, s.stages.size(), s.stages[rs.stage].name.c_str(),
                       w.time, rate, rate * double(w.p.size()), duration_text(left).c_str());
        }
      }
      rs.stage_actions_done = 0;
    }
    history.write(w, rs.stage - 1);
    if (s.output.vtk_interval <= 0 ||
        w.time > rs.next_vtk_time - s.output.vtk_interval + 0.5 * w.dt) {
      write_vtk_frame(vtk, w);
      ++rs.vtk_frames;
    }
    save_checkpoint((tmp / "final.h5").string(), w, rs, s.hash);
  } catch (const InstabilityError& e) {
    status = "unstable";
    message = e.what();
    code = 3;
  }
  history.close();
  write_summary();
  if (code != 0) {
    std::fprintf(stderr,
                 "terron: run stopped: %s\n  partial results and the last good checkpoint (if "
                 "any was due) are in %s\n",
                 message.c_str(), tmp.string().c_str());
    return code;
  }
  std::error_code ec;
  fs::remove(checkpoint, ec);  // the finished run has final.h5; a stale periodic one only misleads
  publish_output(folders);
  if (!o.quiet)
    std::fprintf(stderr, "terron: finished %s: %lld steps, t = %.4g s; results in %s\n",
                 s.name.c_str(), (long long)w.step_count, w.time, out.string().c_str());
  return 0;
}

}  // namespace terron
