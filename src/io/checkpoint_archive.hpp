// The two archives that the checkpoint field lists (checkpoint_fields.hpp) are run with:
// FieldWriter stores each named field, FieldReader reads it back into the same member.
// Both speak one vocabulary, so a field list is written once and serves both ways:
//   group(name)                      a group (the reader has nothing to do)
//   field(name, v)                   a value in its own HDF5 type: a number (scalar), a
//                                    string, a Vec3 or quaternion (3 or 4 values), a
//                                    std::array, a vector of numbers (1-D) or of Vec3 (n x 3),
//                                    waypoints (n x 4: t x y z)
//   field(name, as<S>(v))            v stored as S: a std::size_t, bool or enum, or a vector
//                                    of enums
//   values(name, a, b, ...)          several doubles in one 1-D dataset
//   column(name, rows, &Row::member) one member of every row, as one dataset
//   identity(name, s, what)          a name that must equal the scenario's (read: compared)
//   count(name, rows, what)          how many rows; must equal the scenario's (read: compared)
//   has(name)                        whether the file has a dataset that older files lack
// Shapes are checked as values are read; what the values mean is checked by the loader.
#pragma once
#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "io/checkpoint_hdf5.hpp"
#include "world/tool.hpp"
#include "world/world.hpp"

namespace terron::checkpoint_io {

// Vec3 arrays are stored as n x 3 doubles straight from the vectors' storage.
static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 must be 3 packed doubles");

// v, stored in the checkpoint as S (an HDF5 type) rather than as its own type T.
template <class S, class T>
struct As {
  T& value;
};
template <class S, class T>
As<S, T> as(T& v) {
  return {v};
}

// A name for the rows of a table, for the reader's message when its columns disagree.
inline const char* rows_called(const Servo*) { return "servo"; }

class FieldWriter {
 public:
  explicit FieldWriter(H5Writer& out) : out_(out) {}

  void group(const std::string& name) { out_.group(name); }
  bool has(const std::string&) const { return true; }

  template <class T>
  void field(const std::string& name, const T& v) {
    out_.scalar(name, v);
  }
  void field(const std::string& name, const std::string& s) { out_.string(name, s); }
  void field(const std::string& name, const Vec3& v) { out_.array(name, v.data(), 3); }
  // x y z w, Eigen's storage order.
  void field(const std::string& name, const Eigen::Quaterniond& q) {
    out_.array(name, q.coeffs().data(), 4);
  }
  template <class T, std::size_t N>
  void field(const std::string& name, const std::array<T, N>& a) {
    out_.array(name, a.data(), N);
  }
  template <class T>
  void field(const std::string& name, const std::vector<T>& v) {
    out_.array(name, v.data(), v.size());
  }
  void field(const std::string& name, const std::vector<Vec3>& v) {
    out_.array(name, v.empty() ? nullptr : v[0].data(), v.size(), 3);
  }
  void field(const std::string& name, const std::vector<Waypoint>& path) {
    std::vector<double> flat;
    for (const Waypoint& p : path)
      flat.insert(flat.end(), {p.t, p.position.x(), p.position.y(), p.position.z()});
    out_.array(name, flat.data(), path.size(), 4);
  }
  template <class S, class T>
  void field(const std::string& name, As<S, const T> v) {
    out_.scalar(name, S(v.value));
  }
  template <class S, class T>
  void field(const std::string& name, As<S, const std::vector<T>> v) {
    std::vector<S> stored(v.value.size());
    for (std::size_t i = 0; i < stored.size(); ++i) stored[i] = S(v.value[i]);
    field(name, stored);
  }

  template <class... D>
  void values(const std::string& name, const D&... v) {
    const double packed[] = {v...};
    out_.array(name, packed, sizeof...(v));
  }
  template <class Row, class M>
  void column(const std::string& name, const std::vector<Row>& rows, M Row::*member) {
    std::vector<M> c(rows.size());
    for (std::size_t k = 0; k < rows.size(); ++k) c[k] = rows[k].*member;
    field(name, c);
  }
  void identity(const std::string& name, const std::string& s, const std::string&) {
    out_.string(name, s);
  }
  template <class Row>
  void count(const std::string& name, const std::vector<Row>& rows, const char*) {
    out_.scalar(name, std::uint64_t(rows.size()));
  }

 private:
  H5Writer& out_;
};

class FieldReader {
 public:
  explicit FieldReader(const H5Reader& in) : in_(in) {}

  void group(const std::string&) {}
  bool has(const std::string& name) const { return in_.exists(name); }

  template <class T>
  void field(const std::string& name, T& v) {
    v = in_.scalar<T>(name);
  }
  void field(const std::string& name, std::string& s) { s = in_.string(name); }
  void field(const std::string& name, Vec3& v) {
    const std::array<double, 3> c = fixed<double, 3>(name);
    v = Vec3(c[0], c[1], c[2]);
  }
  void field(const std::string& name, Eigen::Quaterniond& q) {
    const std::array<double, 4> c = fixed<double, 4>(name);
    q = Eigen::Quaterniond(c[3], c[0], c[1], c[2]);
  }
  template <class T, std::size_t N>
  void field(const std::string& name, std::array<T, N>& a) {
    a = fixed<T, N>(name);
  }
  template <class T>
  void field(const std::string& name, std::vector<T>& v) {
    v = in_.array<T>(name);
  }
  void field(const std::string& name, std::vector<Vec3>& v) {
    const std::vector<double> flat = in_.array<double>(name, 3);
    v.resize(flat.size() / 3);
    if (!v.empty()) std::memcpy(v[0].data(), flat.data(), flat.size() * sizeof(double));
  }
  void field(const std::string& name, std::vector<Waypoint>& path) {
    const std::vector<double> flat = in_.array<double>(name, 4);
    path.clear();
    for (std::size_t r = 0; r + 3 < flat.size(); r += 4)
      path.push_back({flat[r], Vec3(flat[r + 1], flat[r + 2], flat[r + 3])});
  }
  template <class S, class T>
  void field(const std::string& name, As<S, T> v) {
    v.value = T(in_.scalar<S>(name));
  }
  template <class S, class T>
  void field(const std::string& name, As<S, std::vector<T>> v) {
    const std::vector<S> stored = in_.array<S>(name);
    v.value.resize(stored.size());
    for (std::size_t i = 0; i < stored.size(); ++i) v.value[i] = T(stored[i]);
  }

  template <class... D>
  void values(const std::string& name, D&... v) {
    const std::array<double, sizeof...(v)> packed = fixed<double, sizeof...(v)>(name);
    std::size_t k = 0;
    ((v = packed[k++]), ...);
  }
  // The rows are already there (as many as the table has); each column must fill them all.
  template <class Row, class M>
  void column(const std::string& name, std::vector<Row>& rows, M Row::*member) {
    std::vector<M> c;
    field(name, c);
    if (c.size() != rows.size())
      fail(in_.path(),
           std::string(rows_called(static_cast<Row*>(nullptr))) + " arrays have different lengths");
    for (std::size_t k = 0; k < rows.size(); ++k) rows[k].*member = c[k];
  }
  // s holds the scenario's name; the checkpoint's must be the same.
  void identity(const std::string& name, const std::string& s, const std::string& what) {
    const std::string stored = in_.string(name);
    if (stored != s)
      fail(in_.path(),
           what + " is named '" + stored + "' in the checkpoint but '" + s + "' in the scenario");
  }
  // rows holds the scenario's; the checkpoint must have as many.
  template <class Row>
  void count(const std::string& name, const std::vector<Row>& rows, const char* what) {
    const auto n = in_.scalar<std::uint64_t>(name);
    if (n != rows.size())
      fail(in_.path(), "has " + std::to_string(n) + " " + what + " but the scenario defines " +
                           std::to_string(rows.size()));
  }

 private:
  // Exactly N values in a 1-D dataset.
  template <class T, std::size_t N>
  std::array<T, N> fixed(const std::string& name) const {
    const std::vector<T> a = in_.array<T>(name);
    if (a.size() != N)
      fail(in_.path(), "dataset " + name + " must hold " + std::to_string(N) + " values");
    std::array<T, N> c{};
    std::copy(a.begin(), a.end(), c.begin());
    return c;
  }

  const H5Reader& in_;
};

}  // namespace terron::checkpoint_io
