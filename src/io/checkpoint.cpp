// Saving and loading checkpoints (layout in checkpoint.hpp, fields in checkpoint_fields.hpp,
// HDF5 in checkpoint_hdf5.{hpp,cpp}). A load reads everything into a staged copy, checks it,
// and only then replaces the world: a refused file leaves the caller's world as it was.
#include "io/checkpoint.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <system_error>
#include <utility>
#include <vector>

#include "core/error.hpp"
#include "io/checked_file.hpp"
#include "io/checkpoint_check.hpp"
#include "io/checkpoint_fields.hpp"
#include "io/checkpoint_hdf5.hpp"

namespace terron {

namespace {

namespace fs = std::filesystem;
using namespace checkpoint_io;

constexpr char kProgram[] = "terron";

std::string hex(std::uint64_t v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "0x%016llx", static_cast<unsigned long long>(v));
  return buf;
}

// ---------------------------------------------------------------- writing

void write_all(H5Writer& out, const World& w, const RunState& rs, std::uint64_t scenario_hash) {
  out.root_attribute("program", std::string(kProgram));
  out.root_attribute("format_version", kCheckpointFormatVersion);
  out.root_attribute("scenario_hash", scenario_hash);
  FieldWriter ar(out);
  particle_fields(ar, w.p);
  neighbour_fields(ar, w.nl);
  world_fields(ar, w);
  servo_fields(ar, w.servos);
  wall_fields(ar, w.walls);
  tool_fields(ar, w.tools);
  run_state_fields(ar, rs);
}

// Forces the file's data to the disk before the rename makes it the
// checkpoint, so that a power cut cannot leave a renamed but empty file.
// Returns errno, or 0.
int sync_path(const std::string& name, bool directory) {
  const int fd = ::open(name.c_str(), directory ? O_RDONLY | O_DIRECTORY : O_RDONLY);
  if (fd < 0) return errno;
  const int err = ::fsync(fd) == 0 ? 0 : errno;
  ::close(fd);
  return err;
}

// ---------------------------------------------------------------- reading

// Identity first: nothing else is worth reading from a file that is not ours. Returns the
// format version.
std::int32_t check_identity(const H5Reader& in, std::uint64_t expected_scenario_hash) {
  const std::string& path = in.path();
  if (!in.has_attribute("program") || in.root_string_attribute("program") != kProgram)
    fail(path, "is an HDF5 file but not a terron checkpoint (no program = \"terron\" attribute)");
  const auto version = in.root_attribute<std::int32_t>("format_version");
  if (version > kCheckpointFormatVersion)
    fail(path, "has format version " + std::to_string(version) + ", newer than this program's (" +
                   std::to_string(kCheckpointFormatVersion) +
                   "): it was written by a newer terron");
  if (version < 1) fail(path, "has an invalid format version " + std::to_string(version));
  const auto hash = in.root_attribute<std::uint64_t>("scenario_hash");
  if (hash != expected_scenario_hash)
    fail(path, "was written by a different scenario file (scenario hash " + hex(hash) +
                   " in the checkpoint, " + hex(expected_scenario_hash) +
                   " for the scenario being run)");
  return version;
}

void check_particles(const std::string& path, const ParticleStore& p, std::size_t materials) {
  const std::size_t n = p.id.size();
  for (const auto* len : {&p.x, &p.v, &p.w, &p.f, &p.t})
    if (len->size() != n) fail(path, "particle arrays have different lengths");
  for (const auto* len : {&p.r, &p.m, &p.inv_m, &p.inv_I})
    if (len->size() != n) fail(path, "particle arrays have different lengths");
  if (p.material.size() != n || p.mobility.size() != n)
    fail(path, "particle arrays have different lengths");
  for (std::size_t i = 0; i < n; ++i) {
    if (p.material[i] >= materials)
      fail(path, "particle " + std::to_string(p.id[i]) + " has material " +
                     std::to_string(p.material[i]) + " but the scenario defines " +
                     std::to_string(materials) + " materials");
    if (std::uint8_t(p.mobility[i]) > std::uint8_t(Mobility::fixed))
      fail(path, "invalid mobility of particle " + std::to_string(p.id[i]));
  }
}

// n: the number of particles.
void check_neighbours(const std::string& path, const NeighbourList& nl, std::size_t n) {
  const std::size_t npairs = nl.pi.size();
  if (nl.pj.size() != npairs || nl.history.shear.size() != npairs ||
      nl.history.flags.size() != npairs || nl.history.delta0.size() != npairs ||
      nl.history.bond_damage.size() != npairs)
    fail(path, "neighbour list arrays have different lengths");
  for (std::size_t k = 0; k < npairs; ++k)
    if (nl.pi[k] < 0 || nl.pj[k] <= nl.pi[k] || std::size_t(nl.pj[k]) >= n)
      fail(path, "neighbour pair " + std::to_string(k) + " refers to missing particles");
}

void check_active(const std::string& path, const std::vector<Index>& active, std::size_t npairs) {
  for (Index k : active)
    if (k < 0 || std::size_t(k) >= npairs) fail(path, "dataset /world/active is out of range");
}

void check_walls(const std::string& path, const std::vector<Wall>& walls, std::size_t materials,
                 std::size_t n) {
  for (const Wall& wall : walls) {
    const std::string& name = wall.name;
    if (wall.shape != WallShape::plane && wall.shape != WallShape::cylinder)
      fail(path, "wall '" + name + "' has an invalid shape");
    if (wall.material >= materials)
      fail(path, "wall '" + name + "' has material " + std::to_string(wall.material) +
                     " but the scenario defines " + std::to_string(materials) + " materials");
    if (wall.shear.size() != wall.cand.size() || wall.flags.size() != wall.cand.size())
      fail(path, "wall '" + name + "' has contact arrays of different lengths");
    for (Index i : wall.cand)
      if (i < 0 || std::size_t(i) >= n)
        fail(path, "wall '" + name + "' lists a missing particle as a contact candidate");
  }
}

// An offsets array of a CSR: n + 1 non-decreasing entries from 0 to `total`.
bool valid_offsets(const std::vector<Index>& start, std::size_t n, std::size_t total) {
  if (start.size() != n + 1 || start[0] != 0 || std::size_t(start[n]) != total) return false;
  for (std::size_t k = 0; k < n; ++k)
    if (start[k + 1] < start[k]) return false;
  return true;
}

void check_tool(const std::string& path, const Tool& t, std::size_t n) {
  const std::size_t nc = t.cand.size(), nh = t.hist_key.size();
  const auto ntri = Index(t.shape->mesh().num_triangles());
  bool ok = valid_offsets(t.tri_start, nc, t.cand_tris.size()) &&
            valid_offsets(t.hist_start, nc, nh) && t.hist_shear.size() == nh &&
            t.hist_flags.size() == nh;
  for (Index i : t.cand) ok = ok && i >= 0 && std::size_t(i) < n;
  for (Index tri : t.cand_tris) ok = ok && tri >= 0 && tri < ntri;
  if (!ok)
    fail(path, "tool '" + t.name +
                   "' has inconsistent candidate or history arrays (or refers to "
                   "particles or triangles that do not exist)");
}

// Format version 1 had no /tools: such a file fits only a scenario without tools.
void read_tools(FieldReader& ar, const std::string& path, std::int32_t version,
                std::vector<Tool>& tools, std::size_t n) {
  if (version >= 2)
    tool_fields(ar, tools);
  else if (!tools.empty())
    fail(path, "has 0 tools but the scenario defines " + std::to_string(tools.size()));
  for (Tool& t : tools) {
    check_tool(path, t, n);
    t.update_pose();
  }
}

void check_servos(const std::string& path, const std::vector<Servo>& servos, std::size_t walls) {
  for (std::size_t k = 0; k < servos.size(); ++k)
    if (servos[k].wall < 0 || std::size_t(servos[k].wall) >= walls)
      fail(path, "servo " + std::to_string(k) + " drives a wall that does not exist");
}

// Everything is read into `next` (whose walls and tools are the scenario's, for their names
// and meshes) and checked; w itself is only read here.
void read_all(const H5Reader& in, std::int32_t version, const World& w, World& next, RunState& r) {
  const std::string& path = in.path();
  FieldReader ar(in);
  particle_fields(ar, next.p);
  check_particles(path, next.p, w.materials.size());
  const std::size_t n = next.p.id.size();
  neighbour_fields(ar, next.nl);
  if (!in.exists("/neighbours/bond_damage"))
    next.nl.history.bond_damage.assign(next.nl.pi.size(), 0.0);
  check_neighbours(path, next.nl, n);
  world_fields(ar, next);
  check_active(path, next.active_, next.nl.pi.size());
  next.walls = w.walls;
  wall_fields(ar, next.walls);
  check_walls(path, next.walls, w.materials.size(), n);
  next.tools = w.tools;
  read_tools(ar, path, version, next.tools, n);
  // Servo rows: as many as the file has servos; each column must have as many.
  next.servos.resize(in.array<Index>("/servos/wall").size());
  servo_fields(ar, next.servos);
  check_servos(path, next.servos, next.walls.size());
  run_state_fields(ar, r);
  check_checkpoint_state(path, {next.p, next.nl, next.walls, next.tools, next.servos, r, next.dt,
                                next.time, next.gravity});
}

// Moves and copies that cannot fail: what world_fields and the other lists restore.
void commit(World& next, World& w) {
  w.p = std::move(next.p);
  w.nl = std::move(next.nl);
  w.walls.swap(next.walls);
  w.tools.swap(next.tools);
  w.servos.swap(next.servos);
  w.dt = next.dt;
  w.time = next.time;
  w.step_count = next.step_count;
  w.local_damping = next.local_damping;
  w.gravity = next.gravity;
  w.last_build_step_ = next.last_build_step_;
  w.reorder_on_build = next.reorder_on_build;
  w.rng.state = next.rng.state;
  w.active_.swap(next.active_);
}

}  // namespace

void save_checkpoint(const std::string& path, const World& w, const RunState& rs,
                     std::uint64_t scenario_hash) {
  QuietHdf5 quiet;
  // Unique per call, process and machine: two runs that publish the same cache
  // entry at once must not write (or HDF5-lock) one temporary file.
  const std::string tmp = path + unique_temporary_suffix();
  bool created = false;  // remove only a .tmp this call made
  auto discard_tmp = [&] {
    std::error_code ec;
    if (created) fs::remove(tmp, ec);
  };
  try {
    H5Writer out(tmp, path);
    created = true;
    write_all(out, w, rs, scenario_hash);
    out.close();
    if (const int err = sync_path(tmp, false))
      fail(path, "cannot flush " + tmp + " to disk: " + std::strerror(err));
    std::error_code ec;
    fs::rename(tmp, path, ec);
    if (ec) fail(path, "cannot rename " + tmp + " over it: " + ec.message());
  } catch (const Error& e) {
    discard_tmp();
    throw Error(std::string(e.what()) + " (any previous checkpoint there is unchanged)");
  } catch (...) {
    discard_tmp();
    throw;
  }
  // Makes the rename itself durable; best effort, the new checkpoint is complete.
  const fs::path dir = fs::path(path).parent_path();
  sync_path(dir.empty() ? std::string(".") : dir.string(), true);
}

void load_checkpoint(const std::string& path, World& w, RunState& rs,
                     std::uint64_t expected_scenario_hash) {
  QuietHdf5 quiet;
  const H5Reader in(path);
  const std::int32_t version = check_identity(in, expected_scenario_hash);
  World next;
  RunState r;
  read_all(in, version, w, next, r);
  commit(next, w);
  rs = r;
}

}  // namespace terron
