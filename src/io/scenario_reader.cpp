// Reads a scenario file with toml++ and refuses, with file, line, key and the
// allowed range, anything unknown or physically invalid.
#include <filesystem>
#include <fstream>
#include <sstream>

#include "contact/registry.hpp"
#include "core/error.hpp"
#include "core/hash.hpp"
#include "core/number_text.hpp"
#include "io/material_io.hpp"
#include "io/scenario.hpp"
#include "io/scenario_checks.hpp"
#include "io/strict_toml.hpp"
#include "io/tool_keys.hpp"

namespace terron {

namespace {}  // namespace

void read_contact_model(StrictTable& c, ContactModel& model) {
  for (const char* mode : {"normal", "damping", "tangential", "cohesion", "rolling"}) {
    if (!c.has(mode)) continue;
    const std::string kw = c.string(mode);
    if (!select_sub_model(model, mode, kw)) {
      std::string allowed;
      for (const auto& k : keywords_for(mode)) allowed += (allowed.empty() ? "" : ", ") + k;
      c.fail(mode, "unknown sub-model; allowed: " + allowed + " (terron --list-models)");
    }
  }
  model.bond_distance_factor = c.number("bond_distance_factor", model.bond_distance_factor);
  if (!(model.bond_distance_factor >= 1.0 && model.bond_distance_factor < 2.0))
    c.fail("bond_distance_factor", "allowed: 1 <= factor < 2 (of r_a + r_b)");
  model.bond_starts_unloaded = c.boolean("bond_starts_unloaded", model.bond_starts_unloaded);
  model.bond_reform = c.boolean("bond_reform", model.bond_reform);
  c.finish();
}

namespace {

std::uint16_t material_ref(StrictTable& t, const Scenario& s, const std::string& key) {
  const std::string name = t.string(key);
  auto it = s.material_index.find(name);
  if (it == s.material_index.end()) {
    std::string known;
    for (const auto& m : s.materials) known += (known.empty() ? "" : ", ") + m.name;
    t.fail(key, "no [[materials]] entry has this name; known: " + known);
  }
  return it->second;
}

double positive(StrictTable& t, const std::string& key, const std::string& unit) {
  const double v = t.number(key);
  if (!(v > 0)) t.fail(key, "must be > 0 " + unit);
  return v;
}

Vec3 unit_vector(StrictTable& t, const std::string& key, const Vec3& fallback) {
  const Vec3 v = t.vec3(key, fallback);
  if (!(v.norm() > 0)) t.fail(key, "must be a non-zero vector");
  return v.normalized();
}

RegionSpec read_region(StrictTable t) {
  RegionSpec r;
  r.type = t.string("type");
  if (r.type == "box") {
    r.min = t.vec3("min");
    r.max = t.vec3("max");
    if (!((r.max - r.min).minCoeff() > 0)) t.fail("max", "must exceed min in x, y and z");
  } else if (r.type == "cylinder") {
    r.centre = t.vec3("centre");
    r.radius = positive(t, "radius", "m");
    r.height = positive(t, "height", "m");
  } else {
    t.fail("type", "allowed: \"box\" or \"cylinder\"");
  }
  t.finish();
  return r;
}

GeneratorSpec read_generator(StrictTable& t, const Scenario& s) {
  GeneratorSpec g;
  g.line = t.line();
  g.method = t.string("method", "hcp");
  if (g.method != "hcp") t.fail("method", "allowed: \"hcp\" (hexagonal close-packed seeds)");
  g.material = material_ref(t, s, "material");
  g.count = t.integer("count", 0);
  if (g.count <= 0) t.fail("count", "must be a positive integer");
  g.radius_min = positive(t, "radius_min", "m");
  g.radius_max = positive(t, "radius_max", "m");
  if (g.radius_max < g.radius_min) t.fail("radius_max", "must be >= radius_min");
  g.region = read_region(t.table("region"));
  // The lattice is walked site by site: a region millions of grains across
  // would take hours to walk even for a small count.
  const RegionSpec& r = g.region;
  const Vec3 extent =
      r.type == "box" ? Vec3(r.max - r.min) : Vec3(2 * r.radius, 2 * r.radius, r.height);
  if (!(extent.maxCoeff() / (2 * g.radius_max) < 1e6))
    t.fail("region", "is " + number_text(extent.maxCoeff() / (2 * g.radius_max)) +
                         " grains (2 radius_max) across; allowed: fewer than 1e6 per axis");
  t.finish();
  return g;
}

WallSpec read_wall(StrictTable& t, const Scenario& s) {
  WallSpec w;
  w.line = t.line();
  w.name = t.string("name");
  w.shape = t.string("shape", "plane");
  w.material = material_ref(t, s, "material");
  w.velocity = t.vec3("velocity", Vec3::Zero());
  if (w.shape == "plane") {
    w.point = t.vec3("point");
    w.normal = unit_vector(t, "normal", Vec3::UnitZ());
    if (t.has("half_u") || t.has("half_v")) {
      w.u_axis = unit_vector(t, "u_axis", Vec3::UnitX());
      if (std::abs(w.u_axis.dot(w.normal)) > 1e-9) t.fail("u_axis", "must be normal to 'normal'");
      w.half_u = positive(t, "half_u", "m");
      w.half_v = positive(t, "half_v", "m");
    }
  } else if (w.shape == "cylinder") {
    w.point = t.vec3("base_centre");
    w.normal = unit_vector(t, "axis", Vec3::UnitZ());
    w.radius = positive(t, "radius", "m");
    w.length = positive(t, "length", "m");
  } else {
    t.fail("shape", "allowed: \"plane\" or \"cylinder\" (inner surface)");
  }
  t.finish();
  return w;
}

// [[tools]] and stage tool motions. `waypoints` is an array of [t, x, y, z] arrays, which
// StrictTable (flat values only) does not read: it is taken from the raw node, and marked
// read so that other unknown keys are still refused. (The table itself is not copied: a
// copy would lose the source lines that messages name.)
const toml::node* waypoints_of(const toml::table& raw, StrictTable& t) {
  t.touch("waypoints");
  return raw.get("waypoints");
}

std::vector<std::array<double, 4>> read_waypoints(const toml::node& n, const StrictTable& t) {
  const std::string where =
      t.file() + ":" + std::to_string(n.source().begin.line) + ": [" + t.section() + "] waypoints";
  const toml::array* a = n.as_array();
  std::vector<std::array<double, 4>> out;
  if (!a || a->empty())
    throw Error(where +
                ": expected a non-empty array of [t, x, y, z], like [[0.5, 0.1, 0.0, 0.0]]");
  for (const toml::node& e : *a) {
    const toml::array* row = e.as_array();
    std::array<double, 4> w{};
    bool ok = row && row->size() == 4;
    for (std::size_t c = 0; ok && c < 4; ++c) {
      const auto v = (*row)[c].value<double>();
      ok = v && ((*row)[c].is_floating_point() || (*row)[c].is_integer()) && std::isfinite(*v);
      if (ok) w[c] = *v;
    }
    if (!ok) throw Error(where + ": each waypoint is [t, x, y, z]: 4 finite numbers (s, m, m, m)");
    if (!(w[0] >= 0.0) || (!out.empty() && !(w[0] > out.back()[0])))
      throw Error(where +
                  ": waypoint times (s after the motion starts) must be >= 0 and "
                  "strictly increasing; got " +
                  number_text(w[0]) + " s" +
                  (out.empty() ? std::string() : " after " + number_text(out.back()[0]) + " s"));
    out.push_back(w);
  }
  return out;
}

ToolMotionSpec read_motion(StrictTable& t, const toml::node* waypoints) {
  ToolMotionSpec m;
  m.line = t.line();
  m.velocity = t.vec3("velocity", Vec3::Zero());
  m.angular_velocity = t.vec3("angular_velocity_deg_s", Vec3::Zero()) * (M_PI / 180.0);
  m.ramp_time = t.number("ramp_time", 0.0);
  if (!(m.ramp_time >= 0)) t.fail("ramp_time", "must be >= 0 s");
  if (waypoints) {
    if (t.has("velocity"))
      t.fail("velocity", "give either velocity or waypoints (a path), not both");
    m.waypoints = read_waypoints(*waypoints, t);
  }
  return m;
}

ToolSpec read_tool(const toml::table& raw, const Scenario& s) {
  StrictTable t(raw, s.path, "tools");
  const toml::node* waypoints = waypoints_of(raw, t);
  ToolSpec ts;
  ts.line = t.line();
  ts.name = t.string("name");
  const ToolMeshKeys keys = read_tool_mesh_keys(t, s.path, 1.0);
  ts.mesh = keys.mesh;
  ts.path = keys.path;
  ts.scale = keys.scale;
  ts.search = keys.search;
  ts.rotation_deg = t.vec3("rotation_deg", Vec3::Zero());
  ts.position = t.vec3("position", Vec3::Zero());
  ts.material = material_ref(t, s, "material");
  ts.reference_point = t.vec3("reference_point", ts.position);
  ts.motion = read_motion(t, waypoints);
  if (!ts.motion.waypoints.empty() && ts.motion.waypoints[0][0] == 0.0) {
    const auto& w = ts.motion.waypoints[0];
    if ((Vec3(w[1], w[2], w[3]) - ts.reference_point).norm() > 1e-12)
      t.fail("reference_point",
             "the waypoint at t = 0 must be the reference point (the tool "
             "starts there; a jump would launch the particles it touches)");
  }
  t.finish();
  return ts;
}

// tool_motion = { <tool> = { velocity = [..], angular_velocity_deg_s = [..], ramp_time = ..,
// waypoints = [[t, x, y, z], ..] }, .. }
void read_stage_tool_motion(StrictTable& t, const toml::table* raw_stage, const Scenario& s,
                            StageSpec& st) {
  if (!t.has("tool_motion")) return;
  StrictTable tm = t.table("tool_motion");
  const toml::table* raw = raw_stage ? raw_stage->get_as<toml::table>("tool_motion") : nullptr;
  for (const auto& tool : s.tools) {
    if (!tm.has(tool.name)) continue;
    tm.table(tool.name);  // marks the key as known and checks it is a table
    const toml::table& motion = *raw->get_as<toml::table>(tool.name);
    StrictTable mt(motion, s.path, "stages.tool_motion." + tool.name);
    const toml::node* waypoints = waypoints_of(motion, mt);
    st.tool_motion[tool.name] = read_motion(mt, waypoints);
    mt.finish();
  }
  tm.finish();  // a motion for a tool that does not exist is an unknown key
}

StageSpec read_stage(StrictTable& t, const Scenario& s, const toml::table* raw_stage) {
  StageSpec st;
  st.line = t.line();
  st.name = t.string("name");
  st.duration = positive(t, "duration", "s");
  st.end_when_kinetic_ratio_below = t.number("end_when_kinetic_ratio_below", NAN);
  if (t.has("end_when_kinetic_ratio_below") && !(st.end_when_kinetic_ratio_below > 0))
    t.fail("end_when_kinetic_ratio_below", "must be > 0 (kinetic energy / sum of m |g| r)");
  st.min_duration = t.number("min_duration", 0.0);
  if (!(st.min_duration >= 0 && st.min_duration <= st.duration))
    t.fail("min_duration", "allowed: 0 <= min_duration <= duration");
  st.local_damping = t.number("local_damping", 0.0);
  if (!(st.local_damping >= 0 && st.local_damping < 1))
    t.fail("local_damping", "allowed: 0 <= local_damping < 1");
  auto wall_known = [&](StrictTable& tt, const std::string& key, const std::string& name) {
    for (const auto& w : s.walls)
      if (w.name == name) return;
    tt.fail(key, "no [[walls]] entry is named '" + name + "'");
  };
  if (t.has("wall_velocity")) {
    StrictTable wv = t.table("wall_velocity");
    for (const auto& w : s.walls)
      if (wv.has(w.name)) st.wall_velocity[w.name] = wv.vec3(w.name);
    wv.finish();  // a velocity for a wall that does not exist is an unknown key
  }
  for (StrictTable& sv : t.array_of_tables("servo")) {
    ServoSpec sp;
    sp.wall = sv.string("wall");
    wall_known(sv, "wall", sp.wall);
    sp.pressure = sv.number("pressure", NAN);
    sp.force = sv.number("force", NAN);
    if (std::isnan(sp.pressure) == std::isnan(sp.force))
      sv.fail("wall", "give exactly one of pressure [Pa] or force [N]");
    sp.gain = sv.number("gain", sp.gain);
    if (!(sp.gain > 0 && sp.gain <= 1)) sv.fail("gain", "allowed: 0 < gain <= 1");
    sp.max_speed = sv.number("max_speed", sp.max_speed);
    if (!(sp.max_speed > 0)) sv.fail("max_speed", "must be > 0 m/s");
    sp.velocity = sv.vec3("velocity", Vec3::Zero());
    sv.finish();
    st.servos.push_back(sp);
  }
  st.remove_walls = t.strings("remove_walls");
  for (const auto& n : st.remove_walls) wall_known(t, "remove_walls", n);
  st.form_bonds = t.boolean("form_bonds", false);
  if (st.form_bonds && s.model.cohesion != CohesionModel::bond)
    t.fail("form_bonds", "needs [contact] cohesion = \"bond\"");
  st.trim_above = t.number("trim_above", NAN);
  read_stage_tool_motion(t, raw_stage, s, st);
  t.finish();
  return st;
}

}  // namespace

Scenario parse_scenario(const std::string& text, const std::string& path) {
  toml::table root;
  try {
    root = toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << path << ":" << e.source().begin.line << ": not valid TOML: " << e.description();
    throw Error(os.str());
  }
  Scenario s;
  s.path = path;
  Fnv1a h;
  h.bytes(text.data(), text.size());
  s.hash = h.h;
  StrictTable top(root, path, "");
  // Every top-level key read below (top.finish() then catches any missed here).
  top.refuse_unknown({"name", "seed", "simulation", "contact", "materials", "generate", "walls",
                      "tools", "stages", "output"});
  s.name = top.string("name");
  s.seed = std::uint64_t(top.integer("seed", 1));

  if (top.has("simulation")) {
    StrictTable sim = top.table("simulation");
    s.gravity = sim.vec3("gravity", s.gravity);
    s.dt = sim.number("time_step", NAN);
    if (sim.has("time_step") && !(s.dt > 0)) sim.fail("time_step", "must be > 0 s");
    s.safety_factor = sim.number("safety_factor", s.safety_factor);
    if (!(s.safety_factor > 0 && s.safety_factor <= 1))
      sim.fail("safety_factor", "allowed: 0 < safety_factor <= 1 (of the critical time step)");
    s.skin = sim.number("neighbour_skin", NAN);
    if (sim.has("neighbour_skin") && !(s.skin > 0)) sim.fail("neighbour_skin", "must be > 0 m");
    sim.finish();
  }

  if (top.has("contact")) {
    StrictTable c = top.table("contact");
    read_contact_model(c, s.model);
  }

  for (StrictTable& mt : top.array_of_tables("materials")) {
    Material m = read_material(mt);
    if (s.material_index.count(m.name)) mt.fail("name", "another material has this name");
    s.material_index[m.name] = std::uint16_t(s.materials.size());
    s.materials.push_back(m);
  }
  if (s.materials.empty()) top.fail("materials", "at least one [[materials]] entry is needed");
  {
    std::vector<StrictTable> gens = top.array_of_tables("generate");
    for (StrictTable& g : gens) s.generators.push_back(read_generator(g, s));
    check_generators(top, gens, s.generators);
  }
  for (StrictTable& w : top.array_of_tables("walls")) {
    WallSpec ws = read_wall(w, s);
    for (const auto& o : s.walls)
      if (o.name == ws.name) w.fail("name", "another wall has this name");
    s.walls.push_back(ws);
  }
  const std::vector<StrictTable> tool_tables = top.array_of_tables("tools");
  for (std::size_t k = 0; k < tool_tables.size(); ++k) {
    ToolSpec ts = read_tool(*root["tools"].as_array()->get(k)->as_table(), s);
    for (const auto& o : s.tools)
      if (o.name == ts.name) tool_tables[k].fail("name", "another tool has this name");
    for (const auto& w : s.walls)
      if (w.name == ts.name)
        tool_tables[k].fail("name", "a wall has this name (outputs are named after both)");
    s.tools.push_back(ts);
  }
  {
    std::vector<StrictTable> stages = top.array_of_tables("stages");
    for (std::size_t k = 0; k < stages.size(); ++k) {
      StageSpec st = read_stage(stages[k], s, root["stages"].as_array()->get(k)->as_table());
      // Results (summary, history) are reported by stage name.
      for (const auto& o : s.stages)
        if (o.name == st.name)
          stages[k].fail("name",
                         "another stage (line " + std::to_string(o.line) + ") has this name");
      s.stages.push_back(st);
    }
  }
  if (s.stages.empty()) top.fail("stages", "at least one [[stages]] entry is needed");
  if (top.has("output")) {
    StrictTable o = top.table("output");
    s.output.vtk_interval = o.number("vtk_interval", 0.0);
    s.output.history_interval = o.number("history_interval", 0.0);
    s.output.checkpoint_interval = o.number("checkpoint_interval", 0.0);
    for (const char* k : {"vtk_interval", "history_interval", "checkpoint_interval"}) {
      if (!o.has(k)) continue;
      const double v = o.number(k);
      if (!(v >= 0)) o.fail(k, "must be >= 0 s");
      // Checked against the time step in build_world, once it is known (and
      // checked against the stability limit first).
      if (v > 0 && v < kMinOutputInterval)
        o.fail(k, "must be 0 (default) or at least " + number_text(kMinOutputInterval) +
                      " s: a shorter interval writes a file at every time step");
    }
    o.finish();
  }
  top.finish();
  return s;
}

Scenario read_scenario(const std::string& path) {
  return parse_scenario(slurp_file(path, "scenario file"), path);
}

}  // namespace terron
