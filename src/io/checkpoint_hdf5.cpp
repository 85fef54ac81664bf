// HDF5 file access for checkpoints (see checkpoint_hdf5.hpp). Every value is stored in
// its native binary type, so a load gives back exactly the bits that were saved.
#include "io/checkpoint_hdf5.hpp"

#include <algorithm>
#include <filesystem>
#include <system_error>

#include "core/error.hpp"

namespace terron::checkpoint_io {

namespace {

namespace fs = std::filesystem;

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

// s and its terminating zeros, at least one byte: the buffer of a string_type(s.size()).
std::vector<char> string_bytes(const std::string& s) {
  std::vector<char> buf(s.begin(), s.end());
  buf.resize(std::max<std::size_t>(s.size(), 1), '\0');
  return buf;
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

// The file at `path` opened read-only; refuses what is missing, not a regular file, not
// HDF5, or damaged.
Hid open_for_reading(const std::string& path) {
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
  return file;
}

}  // namespace

QuietHdf5::QuietHdf5() {
  without_hdf5_exit_handler();
  H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

QuietHdf5::~QuietHdf5() {
  H5Eclear2(H5E_DEFAULT);
  H5Eset_auto2(H5E_DEFAULT, func_, data_);
}

// Where the problem was found (e.g. "truncated file: eof = ...").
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

void fail(const std::string& path, const std::string& reason) {
  throw Error("checkpoint '" + path + "': " + reason);
}

// ---------------------------------------------------------------- writing

H5Writer::H5Writer(const std::string& tmp, const std::string& path) : tmp_(tmp), path_(path) {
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

void H5Writer::group(const std::string& name) {
  Hid g(H5Gcreate2(file_.get(), name.c_str(), H5P_DEFAULT, group_plist_.get(), H5P_DEFAULT),
        H5Gclose);
  if (!g.valid() || g.close() < 0)
    fail(path_, "cannot create group " + name + " in " + tmp_ + ": " + hdf5_reason());
}

void H5Writer::string(const std::string& name, const std::string& s) {
  Hid type = string_type(s.size());
  Hid space(H5Screate(H5S_SCALAR), H5Sclose);
  const std::vector<char> buf = string_bytes(s);
  write(name, type.get(), space, buf.data());
}

void H5Writer::root_attribute(const char* name, const std::string& s) {
  Hid type = string_type(s.size());
  Hid space(H5Screate(H5S_SCALAR), H5Sclose);
  const std::vector<char> buf = string_bytes(s);
  attribute(name, type.get(), space, buf.data());
}

void H5Writer::close() {
  if (file_.close() < 0) fail(path_, "cannot finish writing " + tmp_ + ": " + hdf5_reason());
}

void H5Writer::write(const std::string& name, hid_t type, const Hid& space, const void* data) {
  Hid d(H5Dcreate2(file_.get(), name.c_str(), type, space.get(), H5P_DEFAULT, dataset_plist_.get(),
                   H5P_DEFAULT),
        H5Dclose);
  if (!d.valid() ||
      (data != nullptr && H5Dwrite(d.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0) ||
      d.close() < 0)
    fail(path_, "cannot write dataset " + name + " to " + tmp_ + ": " + hdf5_reason());
}

void H5Writer::attribute(const char* name, hid_t type, const Hid& space, const void* data) {
  Hid a(H5Acreate2(file_.get(), name, type, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!a.valid() || H5Awrite(a.get(), type, data) < 0 || a.close() < 0)
    fail(path_,
         std::string("cannot write attribute ") + name + " to " + tmp_ + ": " + hdf5_reason());
}

// ---------------------------------------------------------------- reading

H5Reader::H5Reader(const std::string& path) : path_(path), file_(open_for_reading(path)) {}

std::string H5Reader::root_string_attribute(const char* name) const {
  Hid a = open_attribute(name);
  Hid type(H5Aget_type(a.get()), H5Tclose);
  const std::size_t size = string_size(std::string("attribute ") + name, type.get());
  Hid mem = string_type(size);
  std::vector<char> buf(size + 1, '\0');
  if (H5Aread(a.get(), mem.get(), buf.data()) < 0)
    fail(path_, std::string("cannot read attribute ") + name + ": " + hdf5_reason());
  return std::string(buf.data());
}

std::string H5Reader::string(const std::string& name) const {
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
bool H5Reader::exists(const std::string& name) const {
  std::size_t pos = 0;
  while (pos != std::string::npos) {
    pos = name.find('/', pos + 1);
    const std::string prefix = name.substr(0, pos);
    if (H5Lexists(file_.get(), prefix.c_str(), H5P_DEFAULT) <= 0) return false;
  }
  return true;
}

Hid H5Reader::open_dataset(const std::string& name) const {
  if (!exists(name))
    fail(path_, "dataset " + name +
                    " is missing (the file is damaged or was not written by this program)");
  Hid d(H5Dopen2(file_.get(), name.c_str(), H5P_DEFAULT), H5Dclose);
  if (!d.valid()) fail(path_, "cannot open dataset " + name + ": " + hdf5_reason());
  return d;
}

Hid H5Reader::open_attribute(const char* name) const {
  if (!has_attribute(name)) fail(path_, std::string("attribute ") + name + " is missing");
  Hid a(H5Aopen(file_.get(), name, H5P_DEFAULT), H5Aclose);
  if (!a.valid()) fail(path_, std::string("cannot open attribute ") + name + ": " + hdf5_reason());
  return a;
}

std::size_t H5Reader::rows_of(const std::string& name, const Hid& d, std::size_t cols) const {
  Hid space(H5Dget_space(d.get()), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  hsize_t dims[2] = {0, 0};
  if (rank != (cols == 0 ? 1 : 2) || H5Sget_simple_extent_dims(space.get(), dims, nullptr) < 0 ||
      (cols != 0 && dims[1] != cols)) {
    fail(path_, "dataset " + name + " has the wrong shape (expected " +
                    (cols == 0 ? std::string("a 1-D array") : "n x " + std::to_string(cols)) + ")");
  }
  return std::size_t(dims[0]);
}

// Same class, size and sign as the value it is read into, so that nothing is
// converted (a conversion would silently round or clip).
void H5Reader::check_type(const std::string& what, hid_t stored, hid_t native) const {
  if (H5Tget_class(stored) != H5Tget_class(native) || H5Tget_size(stored) != H5Tget_size(native) ||
      (H5Tget_class(native) == H5T_INTEGER && H5Tget_sign(stored) != H5Tget_sign(native)))
    fail(path_, what + " has an unexpected data type");
}

void H5Reader::check_scalar(const std::string& what, const Hid& space) const {
  if (H5Sget_simple_extent_npoints(space.get()) != 1)
    fail(path_, what + " must hold exactly one value");
}

std::size_t H5Reader::string_size(const std::string& what, hid_t type) const {
  if (H5Tget_class(type) != H5T_STRING || H5Tis_variable_str(type) > 0)
    fail(path_, what + " is not a fixed-length string");
  return H5Tget_size(type);
}

}  // namespace terron::checkpoint_io
