#include "io/vtk_writer.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <numeric>
#include <set>
#include <system_error>
#include <utility>

#include "core/error.hpp"

namespace terron {
namespace fs = std::filesystem;

namespace {

// Arrays are written straight from the caller's memory, which is only valid if Vec3 is exactly
// three packed doubles (no padding from Eigen alignment).
static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 must be three packed doubles");

#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
constexpr const char* kByteOrder = "BigEndian";
#else
constexpr const char* kByteOrder = "LittleEndian";
#endif

[[noreturn]] void throw_io(const char* action, const fs::path& path, int err) {
  throw Error("VTK output: cannot " + std::string(action) + " '" + path.string() +
              "': " + (err != 0 ? std::strerror(err) : "unknown error"));
}

// Owns a FILE*; the large buffer keeps the many small XML writes from becoming syscalls, while
// glibc passes array payloads larger than the buffer straight to write(2).
class OutFile {
 public:
  explicit OutFile(fs::path path) : path_(std::move(path)) {
    file_ = std::fopen(path_.c_str(), "wb");
    if (file_ == nullptr) throw_io("open", path_, errno);
    std::setvbuf(file_, nullptr, _IOFBF, std::size_t{1} << 20);
  }
  OutFile(const OutFile&) = delete;
  OutFile& operator=(const OutFile&) = delete;
  ~OutFile() {
    if (file_ != nullptr) std::fclose(file_);
  }

  void write(const void* data, std::size_t bytes) {
    errno = 0;
    if (bytes > 0 && std::fwrite(data, 1, bytes, file_) != bytes) throw_io("write", path_, errno);
  }
  void write(const std::string& s) { write(s.data(), s.size()); }

  // fclose flushes the buffer, so a full disk is often only reported here.
  void close() {
    std::FILE* f = file_;
    file_ = nullptr;
    errno = 0;
    if (std::fclose(f) != 0) throw_io("write", path_, errno);
  }

 private:
  fs::path path_;
  std::FILE* file_ = nullptr;
};

// Collects the DataArray tags of one file and the payloads they refer to in <AppendedData>, so
// that each tag's offset is known before the XML header is written.
class AppendedFile {
 public:
  using Emit = std::function<void(OutFile&)>;

  std::string array(const char* type, const char* name, int components, std::uint64_t bytes,
                    Emit emit, const std::string& extra = "") {
    std::string tag = "<DataArray type=\"" + std::string(type) + "\" Name=\"" + name +
                      "\" NumberOfComponents=\"" + std::to_string(components) + "\"" + extra +
                      " format=\"appended\" offset=\"" + std::to_string(offset_) + "\"/>\n";
    offset_ += sizeof(std::uint64_t) + bytes;
    blocks_.push_back({bytes, std::move(emit)});
    return tag;
  }

  // n elements of T straight from the caller's memory (a Vec3 element carries 3 components).
  template <typename T>
  std::string raw(const char* type, const char* name, int components, const T* data, std::size_t n,
                  const std::string& extra = "") {
    const std::uint64_t bytes = std::uint64_t{n} * sizeof(T);
    return array(
        type, name, components, bytes, [data, bytes](OutFile& out) { out.write(data, bytes); },
        extra);
  }

  void write(const fs::path& path, const std::string& body) {
    OutFile out(path);
    out.write("<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"" +
              std::string(kByteOrder) + "\" header_type=\"UInt64\">\n<PolyData>\n" + body +
              "</PolyData>\n<AppendedData encoding=\"raw\">\n_");
    for (const Block& b : blocks_) {
      out.write(&b.bytes, sizeof(b.bytes));
      b.emit(out);
    }
    out.write("\n</AppendedData>\n</VTKFile>\n");
    out.close();
  }

 private:
  struct Block {
    std::uint64_t bytes;
    Emit emit;
  };
  std::vector<Block> blocks_;
  std::uint64_t offset_ = 0;
};

// Writes first, first+step, ... as Int64 in chunks, so that a vertex cell per particle costs no
// allocation proportional to n.
AppendedFile::Emit int64_ramp(std::size_t n, std::int64_t first) {
  return [n, first](OutFile& out) {
    std::vector<std::int64_t> chunk(std::min<std::size_t>(n, 1 << 16));
    for (std::size_t done = 0; done < n;) {
      const std::size_t m = std::min(chunk.size(), n - done);
      std::iota(chunk.begin(), chunk.begin() + m, first + static_cast<std::int64_t>(done));
      out.write(chunk.data(), m * sizeof(std::int64_t));
      done += m;
    }
  };
}

std::string piece_tag(std::size_t points, std::size_t verts, std::size_t polys) {
  return "<Piece NumberOfPoints=\"" + std::to_string(points) + "\" NumberOfVerts=\"" +
         std::to_string(verts) + "\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"" +
         std::to_string(polys) + "\">\n";
}

void write_particles(const fs::path& path, const ParticleFrame& p) {
  // Every file carries the same arrays, even an empty frame's: ParaView drops a colouring or
  // filter setting when the array it uses disappears from one time step.
  const std::pair<const void*, const char*> required[] = {
      {p.id, "id"},
      {p.position, "position"},
      {p.radius, "radius"},
      {p.velocity, "velocity"},
      {p.force, "force"},
      {p.angular_velocity, "angular_velocity"},
      {p.coordination, "coordination"},
      {p.intact_bonds, "intact_bonds"},
  };
  for (const auto& [data, name] : required) {
    if (p.n > 0 && data == nullptr) {
      throw Error("VTK output: particle frame for '" + path.string() + "' has " +
                  std::to_string(p.n) + " particles but no " + name + " array");
    }
  }
  // One statement per array: offsets are assigned in call order, which a single expression of
  // operator+ would leave unspecified.
  AppendedFile f;
  std::string body = piece_tag(p.n, p.n, 0) + "<PointData>\n";
  body += f.raw("UInt32", "id", 1, p.id, p.n);
  body += f.raw("Float64", "radius", 1, p.radius, p.n);
  body += f.raw("Float64", "velocity", 3, p.velocity, p.n);
  body += f.raw("Float64", "angular_velocity", 3, p.angular_velocity, p.n);
  body += f.raw("Float64", "force", 3, p.force, p.n);
  body += f.raw("Int32", "coordination", 1, p.coordination, p.n);
  body += f.raw("Int32", "intact_bonds", 1, p.intact_bonds, p.n);
  body += "</PointData>\n<Points>\n";
  body += f.raw("Float64", "Points", 3, p.position, p.n);
  body += "</Points>\n<Verts>\n";
  body += f.array("Int64", "connectivity", 1, 8 * std::uint64_t{p.n}, int64_ramp(p.n, 0));
  body += f.array("Int64", "offsets", 1, 8 * std::uint64_t{p.n}, int64_ramp(p.n, 1));
  body += "</Verts>\n</Piece>\n";
  f.write(path, body);
}

void write_surface(const fs::path& path, const SurfaceFrame& s) {
  const std::size_t nv = s.vertices.size(), nt = s.triangles.size();
  // ParaView does not bounds-check connectivity, so a bad index would crash the viewer later.
  std::vector<std::int64_t> connectivity;
  connectivity.reserve(3 * nt);
  for (std::size_t t = 0; t < nt; ++t) {
    for (Index i : s.triangles[t]) {
      if (i < 0 || static_cast<std::size_t>(i) >= nv) {
        throw Error("VTK output: surface '" + s.name + "' triangle " + std::to_string(t) +
                    " has vertex index " + std::to_string(i) + " outside [0, " +
                    std::to_string(nv) + ") for '" + path.string() + "'");
      }
      connectivity.push_back(i);
    }
  }
  std::vector<std::int64_t> offsets(nt);
  std::iota(offsets.begin(), offsets.end(), 1);
  for (std::int64_t& o : offsets) o *= 3;
  std::vector<Vec3> cell_force(nt, s.force);

  AppendedFile f;
  // Field data sits outside any piece, so VTK needs its tuple count spelled out.
  std::string body = "<FieldData>\n";
  body += f.raw("Float64", "force", 3, &s.force, 1, " NumberOfTuples=\"1\"");
  body += "</FieldData>\n" + piece_tag(nv, 0, nt) + "<CellData>\n";
  body += f.raw("Float64", "force", 3, cell_force.data(), nt);
  body += "</CellData>\n<Points>\n";
  body += f.raw("Float64", "Points", 3, s.vertices.data(), nv);
  body += "</Points>\n<Polys>\n";
  body += f.raw("Int64", "connectivity", 1, connectivity.data(), connectivity.size());
  body += f.raw("Int64", "offsets", 1, offsets.data(), nt);
  body += "</Polys>\n</Piece>\n";
  f.write(path, body);
}

std::string frame_file(const std::string& series, const std::string& stem, std::size_t frame) {
  char index[32];
  std::snprintf(index, sizeof(index), "%06zu", frame);
  return series + "_" + stem + "_" + index + ".vtp";
}

// Shortest text that reads back as the same double, independent of the C locale.
std::string exact_double(double x) {
  char buf[64];
  const auto result = std::to_chars(buf, buf + sizeof(buf), x);
  return std::string(buf, result.ptr);
}

}  // namespace

std::string sanitise_file_stem(const std::string& name) {
  std::string out = name;
  for (char& c : out) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-';
    if (!ok) c = '_';
  }
  return out.empty() ? "unnamed" : out;
}

VtkSeriesWriter::VtkSeriesWriter(fs::path directory, std::string series_name)
    : directory_(directory.empty() ? fs::path(".") : std::move(directory)),
      series_(sanitise_file_stem(series_name)) {
  std::error_code ec;
  fs::create_directories(directory_, ec);
  if (ec) {
    throw Error("VTK output: cannot create directory '" + directory_.string() +
                "': " + ec.message());
  }
  if (!fs::is_directory(directory_, ec)) throw_io("use directory", directory_, ENOTDIR);
}

fs::path VtkSeriesWriter::collection_path() const { return directory_ / (series_ + ".pvd"); }

void VtkSeriesWriter::write_frame(double time, const ParticleFrame& particles,
                                  const std::vector<SurfaceFrame>& surfaces) {
  if (!std::isfinite(time)) {
    throw Error("VTK output: frame time must be finite for series '" + series_ + "'");
  }
  // Check every name before writing anything, so a clash cannot overwrite another part's file.
  std::vector<Entry> frame{
      {time, 0, "particles", frame_file(series_, "particles", frames_written_)}};
  std::set<std::string> stems{"particles"};
  for (std::size_t k = 0; k < surfaces.size(); ++k) {
    const std::string stem = sanitise_file_stem(surfaces[k].name);
    if (!stems.insert(stem).second) {
      throw Error("VTK output: surface name '" + surfaces[k].name + "' (file name part '" + stem +
                  "') clashes with another part of series '" + series_ + "'");
    }
    frame.push_back({time, k + 1, stem, frame_file(series_, stem, frames_written_)});
  }

  write_particles(directory_ / frame[0].file, particles);
  for (std::size_t k = 0; k < surfaces.size(); ++k) {
    write_surface(directory_ / frame[k + 1].file, surfaces[k]);
  }
  entries_.insert(entries_.end(), frame.begin(), frame.end());
  try {
    write_collection();
  } catch (...) {
    entries_.resize(entries_.size() - frame.size());
    throw;
  }
  ++frames_written_;
}

void VtkSeriesWriter::write_collection() const {
  std::string xml = "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\"";
  xml += " byte_order=\"" + std::string(kByteOrder) + "\">\n<Collection>\n";
  for (const Entry& e : entries_) {
    xml += "<DataSet timestep=\"" + exact_double(e.time) + "\" group=\"\" part=\"" +
           std::to_string(e.part) + "\" name=\"" + e.name + "\" file=\"" + e.file + "\"/>\n";
  }
  xml += "</Collection>\n</VTKFile>\n";

  // rename() replaces the old collection atomically, so a run killed mid-write leaves the previous
  // complete .pvd. No fsync: this guards against the process dying, not the machine.
  const fs::path final_path = collection_path();
  fs::path tmp_path = final_path;
  tmp_path += ".tmp";
  OutFile out(tmp_path);
  out.write(xml);
  out.close();
  if (std::rename(tmp_path.c_str(), final_path.c_str()) != 0) {
    const int err = errno;
    std::remove(tmp_path.c_str());
    throw_io("replace", final_path, err);
  }
}

}  // namespace terron
