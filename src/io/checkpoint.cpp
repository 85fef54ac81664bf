// HDF5 checkpoints (layout in checkpoint.hpp). All HDF5 C API use of the
// program is kept in this file. Every value is stored in its native binary
// type, so a load gives back exactly the bits that were saved.
#include "io/checkpoint.hpp"

#include <fcntl.h>
#include <hdf5.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <system_error>
#include <type_traits>
#include <utility>
#include <vector>

#include "core/error.hpp"
#include "io/checkpoint_check.hpp"

namespace terron {

namespace {

namespace fs = std::filesystem;

// Vec3 arrays are written as n x 3 doubles straight from the vectors' storage.
static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 must be 3 packed doubles");
static_assert(sizeof(Mobility) == 1 && sizeof(WallShape) <= sizeof(std::int32_t));

constexpr char kProgram[] = "terron";

// Owns one HDF5 identifier and closes it with the matching H5?close.
class Hid {
 public:
  using Closer = herr_t (*)(hid_t);
  Hid() = default;
  Hid(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  Hid(const Hid&) = delete;
  Hid& operator=(const Hid&) = delete;
  Hid(Hid&& o) noexcept : id_(std::exchange(o.id_, H5I_INVALID_HID)), closer_(o.closer_) {}
  Hid& operator=(Hid&& o) noexcept {
    if (this != &o) {
      close();
      id_ = std::exchange(o.id_, H5I_INVALID_HID);
      closer_ = o.closer_;
    }
    return *this;
  }
  ~Hid() { close(); }
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  // Returns the closer's status: closing a file is where buffered data reaches
  // the disk, so the writer must check it.
  herr_t close() {
    herr_t status = 0;
    if (id_ >= 0) status = closer_(id_);
    id_ = H5I_INVALID_HID;
    return status;
  }

 private:
  hid_t id_ = H5I_INVALID_HID;
  Closer closer_ = nullptr;
};

// HDF5's exit handler closes whatever is still open, and crashes (SIGSEGV in
// H5F__close_cb) on a file whose close has already failed: HDF5 1.10 frees
// such a file but keeps its ID (CVE-2020-10812, HDFFV-11052). A checkpoint
// that hits a full disk is such a file. Every handle of ours is closed by
// Hid before the program exits, so the handler has nothing to do and is not
// installed; this must come before HDF5's first call, which initialises it.
void without_hdf5_exit_handler() {
  static const bool once = (H5dont_atexit(), true);
  (void)once;
}

// Turns HDF5's automatic error printing off for the duration of one call (our
// messages replace it) and restores whatever the host program had set.
class QuietHdf5 {
 public:
  QuietHdf5() {
    without_hdf5_exit_handler();
    H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~QuietHdf5() {
    H5Eclear2(H5E_DEFAULT);
    H5Eset_auto2(H5E_DEFAULT, func_, data_);
  }
  QuietHdf5(const QuietHdf5&) = delete;
  QuietHdf5& operator=(const QuietHdf5&) = delete;

 private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

// The innermost message on HDF5's error stack (where the problem was found,
// e.g. "truncated file: eof = ..."), then clears the stack.
std::string hdf5_reason() {
  std::string reason;
  H5Ewalk2(
      H5E_DEFAULT, H5E_WALK_UPWARD,
      [](unsigned n, const H5E_error2_t* e, void* data) -> herr_t {
        if (n == 0 && e->desc != nullptr) *static_cast<std::string*>(data) = e->desc;
        return 0;
      },
      &reason);
  H5Eclear2(H5E_DEFAULT);
  if (reason.empty()) return "unknown HDF5 error";
  // A failed write's description carries the OS reason among a dump of the
  // call ("time = ..., errno = 27, error message = 'File too large', buf = ..."):
  // keep what it was doing and why.
  const std::string key = "error message = '";
  const std::size_t at = reason.find(key);
  if (at == std::string::npos) return reason;
  const std::size_t from = at + key.size();
  const std::string os = reason.substr(from, reason.find('\'', from) - from);
  const std::size_t colon = reason.find(':');
  return (colon < at ? reason.substr(0, colon) : std::string("write failed")) + " (" + os + ")";
}

[[noreturn]] void fail(const std::string& path, const std::string& reason) {
  throw Error("checkpoint '" + path + "': " + reason);
}

std::string hex(std::uint64_t v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "0x%016llx", static_cast<unsigned long long>(v));
  return buf;
}

template <class T>
hid_t native_type() {
  if constexpr (std::is_same_v<T, double>) return H5T_NATIVE_DOUBLE;
  if constexpr (std::is_same_v<T, std::int32_t>) return H5T_NATIVE_INT32;
  if constexpr (std::is_same_v<T, std::int64_t>) return H5T_NATIVE_INT64;
  if constexpr (std::is_same_v<T, std::uint8_t>) return H5T_NATIVE_UINT8;
  if constexpr (std::is_same_v<T, std::uint16_t>) return H5T_NATIVE_UINT16;
  if constexpr (std::is_same_v<T, std::uint32_t>) return H5T_NATIVE_UINT32;
  if constexpr (std::is_same_v<T, std::uint64_t>) return H5T_NATIVE_UINT64;
}

// A fixed-length string type of `length` bytes (at least one: HDF5 has no empty type).
// Invalid if HDF5 could not make it (a type left 1 byte long would cut the
// string without a word), so that the write or read using it fails, checked.
Hid string_type(std::size_t length) {
  Hid t(H5Tcopy(H5T_C_S1), H5Tclose);
  if (!t.valid() || H5Tset_size(t.get(), length > 0 ? length : 1) < 0 ||
      H5Tset_strpad(t.get(), H5T_STR_NULLPAD) < 0)
    return Hid();
  return t;
}

// File access: HDF5 (1.10.7+) locks files, which fails on file systems without
// locks (some NFS and Lustre mounts); locking is kept where it works and
// skipped where the file system cannot do it.
Hid file_access() {
  Hid fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
#if H5_VERSION_GE(1, 10, 7)
  H5Pset_file_locking(fapl.get(), true, true);
#endif
  return fapl;
}

// ---------------------------------------------------------------- writing

// Writes the file `tmp`; messages name the checkpoint `path` it will become.
class Writer {
 public:
  Writer(const std::string& tmp, const std::string& path) : tmp_(tmp), path_(path) {
    Hid fapl = file_access();
    file_ = Hid(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), H5Fclose);
    if (!file_.valid())
      fail(path_, "cannot create the temporary file " + tmp_ + ": " + hdf5_reason());
    // HDF5 stamps every object with its creation time by default; without the stamps the same
    // state gives the same bytes, so a resumed run's final.h5 equals an uninterrupted one's.
    for (Hid* plist : {&dataset_plist_, &group_plist_})
      if (!plist->valid() || H5Pset_obj_track_times(plist->get(), false) < 0)
        fail(path_, "cannot set up the object properties: " + hdf5_reason());
  }

  void group(const std::string& name) {
    Hid g(H5Gcreate2(file_.get(), name.c_str(), H5P_DEFAULT, group_plist_.get(), H5P_DEFAULT),
          H5Gclose);
    if (!g.valid() || g.close() < 0)
      fail(path_, "cannot create group " + name + " in " + tmp_ + ": " + hdf5_reason());
  }

  // n rows of `cols` values (cols == 0: a 1-D array of n values). Contiguous
  // layout: HDF5 allocates nothing for n == 0, and the write is then skipped
  // because H5Dwrite refuses a null buffer even for an empty selection.
  template <class T>
  void array(const std::string& name, const T* data, std::size_t n, std::size_t cols = 0) {
    const hsize_t dims[2] = {hsize_t(n), hsize_t(cols)};
    Hid space(H5Screate_simple(cols == 0 ? 1 : 2, dims, nullptr), H5Sclose);
    write(name, native_type<T>(), space, n * (cols == 0 ? 1 : cols) > 0 ? data : nullptr);
  }
  template <class T>
  void array(const std::string& name, const std::vector<T>& v) {
    array(name, v.data(), v.size());
  }
  void vec3s(const std::string& name, const std::vector<Vec3>& v) {
    array(name, v.empty() ? nullptr : v[0].data(), v.size(), 3);
  }
  void vec3(const std::string& name, const Vec3& v) { array(name, v.data(), 3); }

  template <class T>
  void scalar(const std::string& name, const T& value) {
    Hid space(H5Screate(H5S_SCALAR), H5Sclose);
    write(name, native_type<T>(), space, &value);
  }

  void string(const std::string& name, const std::string& s) {
    Hid type = string_type(s.size());
    Hid space(H5Screate(H5S_SCALAR), H5Sclose);
    std::vector<char> buf(s.begin(), s.end());
    buf.resize(std::max<std::size_t>(s.size(), 1), '\0');
    write(name, type.get(), space, buf.data());
  }

  template <class T>
  void root_attribute(const char* name, const T& value) {
    Hid space(H5Screate(H5S_SCALAR), H5Sclose);
    attribute(name, native_type<T>(), space, &value);
  }
  void root_attribute(const char* name, const std::string& s) {
    Hid type = string_type(s.size());
    Hid space(H5Screate(H5S_SCALAR), H5Sclose);
    std::vector<char> buf(s.begin(), s.end());
    buf.resize(std::max<std::size_t>(s.size(), 1), '\0');
    attribute(name, type.get(), space, buf.data());
  }

  // Closing flushes HDF5's buffers to the file: only now is the data written.
  void close() {
    if (file_.close() < 0) fail(path_, "cannot finish writing " + tmp_ + ": " + hdf5_reason());
  }

 private:
  void write(const std::string& name, hid_t type, const Hid& space, const void* data) {
    Hid d(H5Dcreate2(file_.get(), name.c_str(), type, space.get(), H5P_DEFAULT,
                     dataset_plist_.get(), H5P_DEFAULT),
          H5Dclose);
    if (!d.valid() ||
        (data != nullptr && H5Dwrite(d.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0) ||
        d.close() < 0)
      fail(path_, "cannot write dataset " + name + " to " + tmp_ + ": " + hdf5_reason());
  }
  void attribute(const char* name, hid_t type, const Hid& space, const void* data) {
    Hid a(H5Acreate2(file_.get(), name, type, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
    if (!a.valid() || H5Awrite(a.get(), type, data) < 0 || a.close() < 0)
      fail(path_,
           std::string("cannot write attribute ") + name + " to " + tmp_ + ": " + hdf5_reason());
  }

  std::string tmp_, path_;
  Hid dataset_plist_{H5Pcreate(H5P_DATASET_CREATE), H5Pclose};
  Hid group_plist_{H5Pcreate(H5P_GROUP_CREATE), H5Pclose};
  Hid file_;
};

std::string wall_group(std::size_t k) { return "/walls/" + std::to_string(k); }
std::string tool_group(std::size_t k) { return "/tools/" + std::to_string(k); }

// Tools (format version 2): pose, motion, candidates and history. The mesh itself comes
// from the scenario, like a wall's shape.
void write_tools(Writer& out, const World& w) {
  out.group("/tools");
  out.scalar("/tools/count", std::uint64_t(w.tools.size()));
  for (std::size_t k = 0; k < w.tools.size(); ++k) {
    const Tool& t = w.tools[k];
    const std::string g = tool_group(k);
    out.group(g);
    out.string(g + "/name", t.name);
    out.array(g + "/orientation", t.orientation.coeffs().data(), 4);  // x y z w
    out.vec3(g + "/reference", t.reference);
    out.array(g + "/orientation_at_build", t.orientation_at_build.coeffs().data(), 4);
    out.vec3(g + "/reference_at_build", t.reference_at_build);
    out.vec3(g + "/velocity", t.velocity);
    out.vec3(g + "/angular_velocity", t.angular_velocity);
    out.vec3(g + "/force", t.force);
    out.vec3(g + "/torque", t.torque);
    out.scalar(g + "/contacts", std::uint64_t(t.contacts));
    const double energy[2] = {t.energy_normal, t.energy_tangential};
    out.array(g + "/energy", energy, 2);
    const ToolMotion& m = t.motion;
    out.vec3(g + "/motion_velocity", m.velocity);
    out.vec3(g + "/motion_angular_velocity", m.angular_velocity);
    out.scalar(g + "/motion_ramp_time", m.ramp_time);
    out.scalar(g + "/motion_start_time", m.start_time);
    out.vec3(g + "/motion_start_position", m.start_position);
    std::vector<double> wp;
    for (const Waypoint& p : m.waypoints)
      wp.insert(wp.end(), {p.t, p.position.x(), p.position.y(), p.position.z()});
    out.array(g + "/motion_waypoints", wp.data(), m.waypoints.size(), 4);
    out.array(g + "/cand", t.cand);
    out.array(g + "/tri_start", t.tri_start);
    out.array(g + "/cand_tris", t.cand_tris);
    out.array(g + "/hist_start", t.hist_start);
    out.array(g + "/hist_key", t.hist_key);
    out.vec3s(g + "/hist_shear", t.hist_shear);
    out.array(g + "/hist_flags", t.hist_flags);
  }
}

void write_all(Writer& out, const World& w, const RunState& rs, std::uint64_t scenario_hash) {
  out.root_attribute("program", std::string(kProgram));
  out.root_attribute("format_version", kCheckpointFormatVersion);
  out.root_attribute("scenario_hash", scenario_hash);

  const ParticleStore& p = w.p;
  out.group("/particles");
  out.array("/particles/id", p.id);
  out.vec3s("/particles/x", p.x);
  out.vec3s("/particles/v", p.v);
  out.vec3s("/particles/w", p.w);
  // f and t too: the next step's first half-kick uses the previous step's forces.
  out.vec3s("/particles/f", p.f);
  out.vec3s("/particles/t", p.t);
  out.array("/particles/r", p.r);
  out.array("/particles/m", p.m);
  out.array("/particles/inv_m", p.inv_m);
  out.array("/particles/inv_I", p.inv_I);
  out.array("/particles/material", p.material);
  std::vector<std::uint8_t> mobility(p.mobility.size());
  for (std::size_t i = 0; i < mobility.size(); ++i) mobility[i] = std::uint8_t(p.mobility[i]);
  out.array("/particles/mobility", mobility);

  const NeighbourList& nl = w.nl;
  out.group("/neighbours");
  out.array("/neighbours/pi", nl.pi);
  out.array("/neighbours/pj", nl.pj);
  out.vec3s("/neighbours/shear", nl.history.shear);
  out.array("/neighbours/flags", nl.history.flags);
  out.array("/neighbours/delta0", nl.history.delta0);
  // x_ref decides when the list is next rebuilt, hence which pairs exist later.
  out.vec3s("/neighbours/x_ref", nl.x_ref);
  out.scalar("/neighbours/skin", nl.skin);
  out.scalar("/neighbours/builds", std::uint64_t(nl.builds));
  out.scalar("/neighbours/bonds_lost_to_stretch", std::uint64_t(nl.bonds_lost_to_stretch));

  out.group("/world");
  out.scalar("/world/dt", w.dt);
  out.scalar("/world/time", w.time);
  out.scalar("/world/step_count", std::int64_t(w.step_count));
  out.scalar("/world/local_damping", w.local_damping);
  out.vec3("/world/gravity", w.gravity);
  out.scalar("/world/last_build_step", std::int64_t(w.last_build_step_));
  out.scalar("/world/reorder_on_build", std::uint8_t(w.reorder_on_build));
  out.array("/world/rng_state", w.rng.state.data(), w.rng.state.size());
  // Recomputed by every step; kept so that contact_count() is right straight after a load.
  out.array("/world/active", w.active_);

  const std::size_t ns = w.servos.size();
  std::vector<std::int32_t> s_wall(ns);
  std::vector<double> s_force(ns), s_gain(ns), s_speed(ns), s_igain(ns), s_esum(ns), s_ksm(ns);
  std::vector<Vec3> s_fixed(ns);
  for (std::size_t k = 0; k < ns; ++k) {
    const Servo& s = w.servos[k];
    s_wall[k] = s.wall;
    s_force[k] = s.target_force;
    s_gain[k] = s.gain;
    s_speed[k] = s.max_speed;
    s_fixed[k] = s.fixed_velocity;
    s_igain[k] = s.integral_gain;
    s_esum[k] = s.error_sum;
    s_ksm[k] = s.stiffness_smoothed;
  }
  out.group("/servos");
  out.array("/servos/integral_gain", s_igain);
  out.array("/servos/error_sum", s_esum);
  out.array("/servos/stiffness_smoothed", s_ksm);
  out.array("/servos/wall", s_wall);
  out.array("/servos/target_force", s_force);
  out.array("/servos/gain", s_gain);
  out.array("/servos/max_speed", s_speed);
  out.vec3s("/servos/fixed_velocity", s_fixed);

  out.group("/walls");
  out.scalar("/walls/count", std::uint64_t(w.walls.size()));
  for (std::size_t k = 0; k < w.walls.size(); ++k) {
    const Wall& wall = w.walls[k];
    const std::string g = wall_group(k);
    out.group(g);
    out.string(g + "/name", wall.name);
    out.scalar(g + "/shape", std::int32_t(wall.shape));
    out.vec3(g + "/origin", wall.origin);
    out.vec3(g + "/normal", wall.normal);
    out.vec3(g + "/u_axis", wall.u_axis);
    out.scalar(g + "/half_u", wall.half_u);
    out.scalar(g + "/half_v", wall.half_v);
    out.scalar(g + "/radius", wall.radius);
    out.scalar(g + "/length", wall.length);
    out.scalar(g + "/material", wall.material);
    out.scalar(g + "/active", std::uint8_t(wall.active));
    out.vec3(g + "/velocity", wall.velocity);
    // force and contact_stiffness drive the servos at the start of the next step.
    out.vec3(g + "/force", wall.force);
    out.scalar(g + "/contact_stiffness", wall.contact_stiffness);
    out.vec3(g + "/displacement_since_build", wall.displacement_since_build);
    out.array(g + "/cand", wall.cand);
    out.vec3s(g + "/shear", wall.shear);
    out.array(g + "/flags", wall.flags);
  }

  write_tools(out, w);

  out.group("/run_state");
  out.scalar("/run_state/stage", rs.stage);
  out.scalar("/run_state/stage_start_time", rs.stage_start_time);
  out.scalar("/run_state/stage_start_step", rs.stage_start_step);
  out.scalar("/run_state/stage_actions_done", rs.stage_actions_done);
  out.scalar("/run_state/vtk_frames", rs.vtk_frames);
  out.scalar("/run_state/next_vtk_time", rs.next_vtk_time);
  out.scalar("/run_state/next_history_time", rs.next_history_time);
  out.scalar("/run_state/next_checkpoint_time", rs.next_checkpoint_time);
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

class Reader {
 public:
  Reader(hid_t file, const std::string& path) : file_(file), path_(path) {}

  bool has_attribute(const char* name) const { return H5Aexists(file_, name) > 0; }

  template <class T>
  T root_attribute(const char* name) const {
    Hid a = open_attribute(name);
    Hid type(H5Aget_type(a.get()), H5Tclose);
    check_type(std::string("attribute ") + name, type.get(), native_type<T>());
    check_scalar(std::string("attribute ") + name, Hid(H5Aget_space(a.get()), H5Sclose));
    T value{};
    if (H5Aread(a.get(), native_type<T>(), &value) < 0)
      fail(path_, std::string("cannot read attribute ") + name + ": " + hdf5_reason());
    return value;
  }
  std::string root_string_attribute(const char* name) const {
    Hid a = open_attribute(name);
    Hid type(H5Aget_type(a.get()), H5Tclose);
    const std::size_t size = string_size(std::string("attribute ") + name, type.get());
    Hid mem = string_type(size);
    std::vector<char> buf(size + 1, '\0');
    if (H5Aread(a.get(), mem.get(), buf.data()) < 0)
      fail(path_, std::string("cannot read attribute ") + name + ": " + hdf5_reason());
    return std::string(buf.data());
  }

  // A 1-D array (cols == 0) or an n x cols array; returns the values and n.
  template <class T>
  std::vector<T> array(const std::string& name, std::size_t cols = 0) const {
    Hid d = open_dataset(name);
    Hid type(H5Dget_type(d.get()), H5Tclose);
    check_type("dataset " + name, type.get(), native_type<T>());
    Hid space(H5Dget_space(d.get()), H5Sclose);
    const int rank = H5Sget_simple_extent_ndims(space.get());
    hsize_t dims[2] = {0, 0};
    if (rank != (cols == 0 ? 1 : 2) || H5Sget_simple_extent_dims(space.get(), dims, nullptr) < 0 ||
        (cols != 0 && dims[1] != cols)) {
      fail(path_, "dataset " + name + " has the wrong shape (expected " +
                      (cols == 0 ? std::string("a 1-D array") : "n x " + std::to_string(cols)) +
                      ")");
    }
    std::vector<T> v(std::size_t(dims[0]) * (cols == 0 ? 1 : cols));
    // H5Dread refuses a null buffer even for zero elements: skip empty arrays.
    if (!v.empty() &&
        H5Dread(d.get(), native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0)
      fail(path_, "cannot read dataset " + name + ": " + hdf5_reason());
    return v;
  }
  std::vector<Vec3> vec3s(const std::string& name) const {
    const std::vector<double> flat = array<double>(name, 3);
    std::vector<Vec3> v(flat.size() / 3);
    if (!v.empty()) std::memcpy(v[0].data(), flat.data(), flat.size() * sizeof(double));
    return v;
  }
  Vec3 vec3(const std::string& name) const {
    const std::vector<double> a = array<double>(name);
    if (a.size() != 3) fail(path_, "dataset " + name + " must hold 3 values");
    return Vec3(a[0], a[1], a[2]);
  }

  template <class T>
  T scalar(const std::string& name) const {
    Hid d = open_dataset(name);
    Hid type(H5Dget_type(d.get()), H5Tclose);
    check_type("dataset " + name, type.get(), native_type<T>());
    check_scalar("dataset " + name, Hid(H5Dget_space(d.get()), H5Sclose));
    T value{};
    if (H5Dread(d.get(), native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, &value) < 0)
      fail(path_, "cannot read dataset " + name + ": " + hdf5_reason());
    return value;
  }

  std::string string(const std::string& name) const {
    Hid d = open_dataset(name);
    Hid type(H5Dget_type(d.get()), H5Tclose);
    const std::size_t size = string_size("dataset " + name, type.get());
    check_scalar("dataset " + name, Hid(H5Dget_space(d.get()), H5Sclose));
    Hid mem = string_type(size);
    std::vector<char> buf(size + 1, '\0');
    if (H5Dread(d.get(), mem.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()) < 0)
      fail(path_, "cannot read dataset " + name + ": " + hdf5_reason());
    return std::string(buf.data());
  }

  // H5Lexists fails (rather than answering no) when a parent group is missing,
  // so walk the path one link at a time.
  bool exists(const std::string& name) const {
    std::size_t pos = 0;
    while (pos != std::string::npos) {
      pos = name.find('/', pos + 1);
      const std::string prefix = name.substr(0, pos);
      if (H5Lexists(file_, prefix.c_str(), H5P_DEFAULT) <= 0) return false;
    }
    return true;
  }

 private:
  Hid open_dataset(const std::string& name) const {
    if (!exists(name))
      fail(path_, "dataset " + name +
                      " is missing (the file is damaged or was not written by this program)");
    Hid d(H5Dopen2(file_, name.c_str(), H5P_DEFAULT), H5Dclose);
    if (!d.valid()) fail(path_, "cannot open dataset " + name + ": " + hdf5_reason());
    return d;
  }
  Hid open_attribute(const char* name) const {
    if (!has_attribute(name)) fail(path_, std::string("attribute ") + name + " is missing");
    Hid a(H5Aopen(file_, name, H5P_DEFAULT), H5Aclose);
    if (!a.valid())
      fail(path_, std::string("cannot open attribute ") + name + ": " + hdf5_reason());
    return a;
  }
  // Same class, size and sign as the value it is read into, so that nothing is
  // converted (a conversion would silently round or clip).
  void check_type(const std::string& what, hid_t stored, hid_t native) const {
    if (H5Tget_class(stored) != H5Tget_class(native) ||
        H5Tget_size(stored) != H5Tget_size(native) ||
        (H5Tget_class(native) == H5T_INTEGER && H5Tget_sign(stored) != H5Tget_sign(native)))
      fail(path_, what + " has an unexpected data type");
  }
  void check_scalar(const std::string& what, const Hid& space) const {
    if (H5Sget_simple_extent_npoints(space.get()) != 1)
      fail(path_, what + " must hold exactly one value");
  }
  std::size_t string_size(const std::string& what, hid_t type) const {
    if (H5Tget_class(type) != H5T_STRING || H5Tis_variable_str(type) > 0)
      fail(path_, what + " is not a fixed-length string");
    return H5Tget_size(type);
  }

  hid_t file_;
  std::string path_;
};

// An offsets array of a CSR: n + 1 non-decreasing entries from 0 to `total`.
bool valid_offsets(const std::vector<Index>& start, std::size_t n, std::size_t total) {
  if (start.size() != n + 1 || start[0] != 0 || std::size_t(start[n]) != total) return false;
  for (std::size_t k = 0; k < n; ++k)
    if (start[k + 1] < start[k]) return false;
  return true;
}

std::vector<Tool> read_tools(const Reader& in, const std::string& path, std::int32_t version,
                             const World& w, std::size_t n) {
  std::vector<Tool> tools = w.tools;
  const std::uint64_t count = version >= 2 ? in.scalar<std::uint64_t>("/tools/count") : 0;
  if (count != tools.size())
    fail(path, "has " + std::to_string(count) + " tools but the scenario defines " +
                   std::to_string(tools.size()));
  auto quaternion = [&](const std::string& name) {
    const std::vector<double> c = in.array<double>(name);
    if (c.size() != 4) fail(path, "dataset " + name + " must hold 4 values");
    return Eigen::Quaterniond(c[3], c[0], c[1], c[2]);
  };
  for (std::size_t k = 0; k < tools.size(); ++k) {
    Tool& t = tools[k];
    const std::string g = tool_group(k);
    const std::string name = in.string(g + "/name");
    if (name != t.name)
      fail(path, "tool " + std::to_string(k) + " is named '" + name + "' in the checkpoint but '" +
                     t.name + "' in the scenario");
    t.orientation = quaternion(g + "/orientation");
    t.reference = in.vec3(g + "/reference");
    t.orientation_at_build = quaternion(g + "/orientation_at_build");
    t.reference_at_build = in.vec3(g + "/reference_at_build");
    t.velocity = in.vec3(g + "/velocity");
    t.angular_velocity = in.vec3(g + "/angular_velocity");
    t.force = in.vec3(g + "/force");
    t.torque = in.vec3(g + "/torque");
    t.contacts = std::size_t(in.scalar<std::uint64_t>(g + "/contacts"));
    const std::vector<double> energy = in.array<double>(g + "/energy");
    if (energy.size() != 2) fail(path, "dataset " + g + "/energy must hold 2 values");
    t.energy_normal = energy[0];
    t.energy_tangential = energy[1];
    ToolMotion& m = t.motion;
    m.velocity = in.vec3(g + "/motion_velocity");
    m.angular_velocity = in.vec3(g + "/motion_angular_velocity");
    m.ramp_time = in.scalar<double>(g + "/motion_ramp_time");
    m.start_time = in.scalar<double>(g + "/motion_start_time");
    m.start_position = in.vec3(g + "/motion_start_position");
    const std::vector<double> wp = in.array<double>(g + "/motion_waypoints", 4);
    m.waypoints.clear();
    for (std::size_t r = 0; r + 3 < wp.size(); r += 4)
      m.waypoints.push_back({wp[r], Vec3(wp[r + 1], wp[r + 2], wp[r + 3])});
    t.cand = in.array<Index>(g + "/cand");
    t.tri_start = in.array<Index>(g + "/tri_start");
    t.cand_tris = in.array<Index>(g + "/cand_tris");
    t.hist_start = in.array<Index>(g + "/hist_start");
    t.hist_key = in.array<std::uint64_t>(g + "/hist_key");
    t.hist_shear = in.vec3s(g + "/hist_shear");
    t.hist_flags = in.array<std::uint8_t>(g + "/hist_flags");
    const std::size_t nc = t.cand.size(), nh = t.hist_key.size();
    const auto ntri = Index(t.shape->mesh().num_triangles());
    bool ok = valid_offsets(t.tri_start, nc, t.cand_tris.size()) &&
              valid_offsets(t.hist_start, nc, nh) && t.hist_shear.size() == nh &&
              t.hist_flags.size() == nh;
    for (Index i : t.cand) ok = ok && i >= 0 && std::size_t(i) < n;
    for (Index tri : t.cand_tris) ok = ok && tri >= 0 && tri < ntri;
    if (!ok)
      fail(path, "tool '" + name +
                     "' has inconsistent candidate or history arrays (or refers to "
                     "particles or triangles that do not exist)");
    t.update_pose();
  }
  return tools;
}

}  // namespace

void save_checkpoint(const std::string& path, const World& w, const RunState& rs,
                     std::uint64_t scenario_hash) {
  QuietHdf5 quiet;
  // Named by the process: two runs that publish the same cache entry at once
  // must not write (or HDF5-lock) one temporary file.
  const std::string tmp = path + ".tmp" + std::to_string(::getpid());
  bool created = false;  // remove only a .tmp this call made
  auto discard_tmp = [&] {
    std::error_code ec;
    if (created) fs::remove(tmp, ec);
  };
  try {
    Writer out(tmp, path);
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
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (!fs::exists(st)) fail(path, "the file does not exist");
  if (!fs::is_regular_file(st)) fail(path, "is not a regular file");
#if H5_VERSION_GE(1, 12, 0)
  const htri_t is_hdf5 = H5Fis_accessible(path.c_str(), H5P_DEFAULT);
#else
  const htri_t is_hdf5 = H5Fis_hdf5(path.c_str());
#endif
  if (is_hdf5 == 0) fail(path, "is not an HDF5 file, so not a checkpoint");
  if (is_hdf5 < 0) fail(path, "cannot be read: " + hdf5_reason());
  Hid fapl = file_access();
  Hid file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl.get()), H5Fclose);
  if (!file.valid())
    fail(path, "cannot be opened as HDF5 (truncated or damaged file): " + hdf5_reason());
  const Reader in(file.get(), path);

  // Identity first: nothing else is worth reading from a file that is not ours.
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

  // Read everything into copies and check it before touching w, so that a
  // refused file leaves the caller's world as it was.
  ParticleStore p;
  p.id = in.array<std::uint32_t>("/particles/id");
  p.x = in.vec3s("/particles/x");
  p.v = in.vec3s("/particles/v");
  p.w = in.vec3s("/particles/w");
  p.f = in.vec3s("/particles/f");
  p.t = in.vec3s("/particles/t");
  p.r = in.array<double>("/particles/r");
  p.m = in.array<double>("/particles/m");
  p.inv_m = in.array<double>("/particles/inv_m");
  p.inv_I = in.array<double>("/particles/inv_I");
  p.material = in.array<std::uint16_t>("/particles/material");
  const std::vector<std::uint8_t> mobility = in.array<std::uint8_t>("/particles/mobility");
  const std::size_t n = p.id.size();
  for (const auto* len : {&p.x, &p.v, &p.w, &p.f, &p.t})
    if (len->size() != n) fail(path, "particle arrays have different lengths");
  for (const auto* len : {&p.r, &p.m, &p.inv_m, &p.inv_I})
    if (len->size() != n) fail(path, "particle arrays have different lengths");
  if (p.material.size() != n || mobility.size() != n)
    fail(path, "particle arrays have different lengths");
  p.mobility.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (p.material[i] >= w.materials.size())
      fail(path, "particle " + std::to_string(p.id[i]) + " has material " +
                     std::to_string(p.material[i]) + " but the scenario defines " +
                     std::to_string(w.materials.size()) + " materials");
    if (mobility[i] > std::uint8_t(Mobility::fixed))
      fail(path, "invalid mobility of particle " + std::to_string(p.id[i]));
    p.mobility[i] = Mobility(mobility[i]);
  }

  NeighbourList nl;
  nl.pi = in.array<Index>("/neighbours/pi");
  nl.pj = in.array<Index>("/neighbours/pj");
  nl.history.shear = in.vec3s("/neighbours/shear");
  nl.history.flags = in.array<std::uint8_t>("/neighbours/flags");
  nl.history.delta0 = in.array<double>("/neighbours/delta0");
  nl.x_ref = in.vec3s("/neighbours/x_ref");
  nl.skin = in.scalar<double>("/neighbours/skin");
  nl.builds = std::size_t(in.scalar<std::uint64_t>("/neighbours/builds"));
  nl.bonds_lost_to_stretch =
      std::size_t(in.scalar<std::uint64_t>("/neighbours/bonds_lost_to_stretch"));
  const std::size_t npairs = nl.pi.size();
  if (nl.pj.size() != npairs || nl.history.shear.size() != npairs ||
      nl.history.flags.size() != npairs || nl.history.delta0.size() != npairs)
    fail(path, "neighbour list arrays have different lengths");
  for (std::size_t k = 0; k < npairs; ++k)
    if (nl.pi[k] < 0 || nl.pj[k] <= nl.pi[k] || std::size_t(nl.pj[k]) >= n)
      fail(path, "neighbour pair " + std::to_string(k) + " refers to missing particles");

  const double dt = in.scalar<double>("/world/dt");
  const double time = in.scalar<double>("/world/time");
  const auto step_count = in.scalar<std::int64_t>("/world/step_count");
  const double local_damping = in.scalar<double>("/world/local_damping");
  const Vec3 gravity = in.vec3("/world/gravity");
  const auto last_build_step = in.scalar<std::int64_t>("/world/last_build_step");
  const bool reorder_on_build = in.scalar<std::uint8_t>("/world/reorder_on_build") != 0;
  const std::vector<std::uint64_t> rng_state = in.array<std::uint64_t>("/world/rng_state");
  if (rng_state.size() != w.rng.state.size())
    fail(path,
         "dataset /world/rng_state must hold " + std::to_string(w.rng.state.size()) + " values");
  std::vector<Index> active = in.array<Index>("/world/active");
  for (Index k : active)
    if (k < 0 || std::size_t(k) >= npairs) fail(path, "dataset /world/active is out of range");

  const auto nwalls = in.scalar<std::uint64_t>("/walls/count");
  if (nwalls != w.walls.size())
    fail(path, "has " + std::to_string(nwalls) + " walls but the scenario defines " +
                   std::to_string(w.walls.size()));
  std::vector<Wall> walls = w.walls;
  for (std::size_t k = 0; k < walls.size(); ++k) {
    Wall& wall = walls[k];
    const std::string g = wall_group(k);
    const std::string name = in.string(g + "/name");
    if (name != wall.name)
      fail(path, "wall " + std::to_string(k) + " is named '" + name + "' in the checkpoint but '" +
                     wall.name + "' in the scenario");
    const auto shape = in.scalar<std::int32_t>(g + "/shape");
    if (shape != std::int32_t(WallShape::plane) && shape != std::int32_t(WallShape::cylinder))
      fail(path, "wall '" + name + "' has an invalid shape");
    wall.shape = WallShape(shape);
    wall.origin = in.vec3(g + "/origin");
    wall.normal = in.vec3(g + "/normal");
    wall.u_axis = in.vec3(g + "/u_axis");
    wall.half_u = in.scalar<double>(g + "/half_u");
    wall.half_v = in.scalar<double>(g + "/half_v");
    wall.radius = in.scalar<double>(g + "/radius");
    wall.length = in.scalar<double>(g + "/length");
    wall.material = in.scalar<std::uint16_t>(g + "/material");
    if (wall.material >= w.materials.size())
      fail(path, "wall '" + name + "' has material " + std::to_string(wall.material) +
                     " but the scenario defines " + std::to_string(w.materials.size()) +
                     " materials");
    wall.active = in.scalar<std::uint8_t>(g + "/active") != 0;
    wall.velocity = in.vec3(g + "/velocity");
    wall.force = in.vec3(g + "/force");
    wall.contact_stiffness = in.scalar<double>(g + "/contact_stiffness");
    wall.displacement_since_build = in.vec3(g + "/displacement_since_build");
    wall.cand = in.array<Index>(g + "/cand");
    wall.shear = in.vec3s(g + "/shear");
    wall.flags = in.array<std::uint8_t>(g + "/flags");
    if (wall.shear.size() != wall.cand.size() || wall.flags.size() != wall.cand.size())
      fail(path, "wall '" + name + "' has contact arrays of different lengths");
    for (Index i : wall.cand)
      if (i < 0 || std::size_t(i) >= n)
        fail(path, "wall '" + name + "' lists a missing particle as a contact candidate");
  }

  std::vector<Tool> tools = read_tools(in, path, version, w, n);

  const std::vector<Index> s_wall = in.array<Index>("/servos/wall");
  const std::vector<double> s_force = in.array<double>("/servos/target_force");
  const std::vector<double> s_gain = in.array<double>("/servos/gain");
  const std::vector<double> s_speed = in.array<double>("/servos/max_speed");
  const std::vector<Vec3> s_fixed = in.vec3s("/servos/fixed_velocity");
  const std::size_t ns = s_wall.size();
  // Files written before the servo had an integral term: proportional servos.
  std::vector<double> s_igain(ns, 0.0), s_esum(ns, 0.0), s_ksm(ns, 0.0);
  if (in.exists("/servos/integral_gain")) {
    s_igain = in.array<double>("/servos/integral_gain");
    s_esum = in.array<double>("/servos/error_sum");
    s_ksm = in.array<double>("/servos/stiffness_smoothed");
    if (s_igain.size() != ns || s_esum.size() != ns || s_ksm.size() != ns)
      fail(path, "servo arrays have different lengths");
  }
  if (s_force.size() != ns || s_gain.size() != ns || s_speed.size() != ns || s_fixed.size() != ns)
    fail(path, "servo arrays have different lengths");
  std::vector<Servo> servos(ns);
  for (std::size_t k = 0; k < ns; ++k) {
    if (s_wall[k] < 0 || std::size_t(s_wall[k]) >= walls.size())
      fail(path, "servo " + std::to_string(k) + " drives a wall that does not exist");
    servos[k].wall = s_wall[k];
    servos[k].target_force = s_force[k];
    servos[k].gain = s_gain[k];
    servos[k].max_speed = s_speed[k];
    servos[k].fixed_velocity = s_fixed[k];
    servos[k].integral_gain = s_igain[k];
    servos[k].error_sum = s_esum[k];
    servos[k].stiffness_smoothed = s_ksm[k];
  }

  RunState r;
  r.stage = in.scalar<std::int32_t>("/run_state/stage");
  r.stage_start_time = in.scalar<double>("/run_state/stage_start_time");
  r.stage_start_step = in.scalar<std::int64_t>("/run_state/stage_start_step");
  r.stage_actions_done = in.scalar<std::int32_t>("/run_state/stage_actions_done");
  r.vtk_frames = in.scalar<std::int64_t>("/run_state/vtk_frames");
  r.next_vtk_time = in.scalar<double>("/run_state/next_vtk_time");
  r.next_history_time = in.scalar<double>("/run_state/next_history_time");
  r.next_checkpoint_time = in.scalar<double>("/run_state/next_checkpoint_time");

  check_checkpoint_state(path, {p, nl, walls, tools, servos, r, dt, time, gravity});

  // Everything was read and checked: commit (moves and copies that cannot fail).
  w.p = std::move(p);
  w.nl = std::move(nl);
  w.walls.swap(walls);
  w.tools.swap(tools);
  w.servos.swap(servos);
  w.dt = dt;
  w.time = time;
  w.step_count = step_count;
  w.local_damping = local_damping;
  w.gravity = gravity;
  w.last_build_step_ = last_build_step;
  w.reorder_on_build = reorder_on_build;
  for (std::size_t k = 0; k < rng_state.size(); ++k) w.rng.state[k] = rng_state[k];
  w.active_.swap(active);
  rs = r;
}

}  // namespace terron
