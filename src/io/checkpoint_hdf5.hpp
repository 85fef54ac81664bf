// The HDF5 side of checkpoints: typed datasets and root attributes in one file, written
// so that the same values give the same bytes, and read back without any conversion.
// All HDF5 C API use of the program is kept in checkpoint_hdf5.{hpp,cpp}; only the
// checkpoint files include this header.
#pragma once
#include <hdf5.h>

#include <cstdint>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "core/types.hpp"

namespace terron::checkpoint_io {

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

// Turns HDF5's automatic error printing off for the duration of one call (our
// messages replace it) and restores whatever the host program had set.
class QuietHdf5 {
 public:
  QuietHdf5();
  ~QuietHdf5();
  QuietHdf5(const QuietHdf5&) = delete;
  QuietHdf5& operator=(const QuietHdf5&) = delete;

 private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

// The innermost message on HDF5's error stack, then clears the stack.
std::string hdf5_reason();

// Throws terron::Error "checkpoint 'PATH': REASON".
[[noreturn]] void fail(const std::string& path, const std::string& reason);

template <class>
inline constexpr bool kNoNativeType = false;

template <class T>
hid_t native_type() {
  if constexpr (std::is_same_v<T, double>)
    return H5T_NATIVE_DOUBLE;
  else if constexpr (std::is_same_v<T, std::int32_t>)
    return H5T_NATIVE_INT32;
  else if constexpr (std::is_same_v<T, std::int64_t>)
    return H5T_NATIVE_INT64;
  else if constexpr (std::is_same_v<T, std::uint8_t>)
    return H5T_NATIVE_UINT8;
  else if constexpr (std::is_same_v<T, std::uint16_t>)
    return H5T_NATIVE_UINT16;
  else if constexpr (std::is_same_v<T, std::uint32_t>)
    return H5T_NATIVE_UINT32;
  else if constexpr (std::is_same_v<T, std::uint64_t>)
    return H5T_NATIVE_UINT64;
  else
    static_assert(kNoNativeType<T>, "no HDF5 type for this value: store it as<...> one");
}

// Writes the file `tmp`; messages name the checkpoint `path` it will become.
class H5Writer {
 public:
  H5Writer(const std::string& tmp, const std::string& path);

  void group(const std::string& name);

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
  void scalar(const std::string& name, const T& value) {
    Hid space(H5Screate(H5S_SCALAR), H5Sclose);
    write(name, native_type<T>(), space, &value);
  }
  void string(const std::string& name, const std::string& s);

  template <class T>
  void root_attribute(const char* name, const T& value) {
    Hid space(H5Screate(H5S_SCALAR), H5Sclose);
    attribute(name, native_type<T>(), space, &value);
  }
  void root_attribute(const char* name, const std::string& s);

  // Closing flushes HDF5's buffers to the file: only now is the data written.
  void close();

 private:
  void write(const std::string& name, hid_t type, const Hid& space, const void* data);
  void attribute(const char* name, hid_t type, const Hid& space, const void* data);

  std::string tmp_, path_;
  Hid dataset_plist_{H5Pcreate(H5P_DATASET_CREATE), H5Pclose};
  Hid group_plist_{H5Pcreate(H5P_GROUP_CREATE), H5Pclose};
  Hid file_;
};

// Reads one open checkpoint file; every refusal names the file.
class H5Reader {
 public:
  // Opens `path` read-only, refusing (with the reason) what is not a readable HDF5 file.
  explicit H5Reader(const std::string& path);

  const std::string& path() const { return path_; }
  bool has_attribute(const char* name) const { return H5Aexists(file_.get(), name) > 0; }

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
  std::string root_string_attribute(const char* name) const;

  // A 1-D array (cols == 0) or an n x cols array, flat.
  template <class T>
  std::vector<T> array(const std::string& name, std::size_t cols = 0) const {
    Hid d = open_dataset(name);
    Hid type(H5Dget_type(d.get()), H5Tclose);
    check_type("dataset " + name, type.get(), native_type<T>());
    const std::size_t rows = rows_of(name, d, cols);
    std::vector<T> v(rows * (cols == 0 ? 1 : cols));
    // H5Dread refuses a null buffer even for zero elements: skip empty arrays.
    if (!v.empty() &&
        H5Dread(d.get(), native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0)
      fail(path_, "cannot read dataset " + name + ": " + hdf5_reason());
    return v;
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
  std::string string(const std::string& name) const;

  // Whether the dataset or group exists (false, not an error, when a parent is missing).
  bool exists(const std::string& name) const;

 private:
  Hid open_dataset(const std::string& name) const;
  Hid open_attribute(const char* name) const;
  // Rows of a 1-D (cols == 0) or n x cols dataset; refuses any other shape.
  std::size_t rows_of(const std::string& name, const Hid& d, std::size_t cols) const;
  void check_type(const std::string& what, hid_t stored, hid_t native) const;
  void check_scalar(const std::string& what, const Hid& space) const;
  std::size_t string_size(const std::string& what, hid_t type) const;

  std::string path_;
  Hid file_;
};

}  // namespace terron::checkpoint_io
