// VTK XML (.vtp + .pvd) output for ParaView, written by hand so that the product does not link
// VTK: Debian's libvtk9-dev conflicts with its paraview package, which users need on the same
// machine. Appended raw binary is also faster than vtkXMLPolyDataWriter (~1 GB/s vs ~600 MB/s).
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/types.hpp"

namespace terron {

// Non-owning views of n particles. All arrays are required when n > 0 (null throws Error); with
// n == 0 they may be null and the file still lists every array, empty.
struct ParticleFrame {
  std::size_t n = 0;
  const std::uint32_t* id = nullptr;
  const Vec3* position = nullptr;
  const double* radius = nullptr;
  const Vec3* velocity = nullptr;
  const Vec3* angular_velocity = nullptr;
  const Vec3* force = nullptr;
  const std::int32_t* coordination = nullptr;  // contacts per particle
  const std::int32_t* intact_bonds = nullptr;  // bonds per particle
};

// One wall or tool, already triangulated in world coordinates.
struct SurfaceFrame {
  std::string name;  // e.g. "base", "blade"; used in file names (sanitised)
  std::vector<Vec3> vertices;
  std::vector<std::array<Index, 3>> triangles;
  Vec3 force = Vec3::Zero();  // reaction force on the surface, written as field data and per-cell
};

// Writes <series>_particles_<frame>.vtp and <series>_<surface>_<frame>.vtp per frame, then
// atomically rewrites <series>.pvd so the series on disk is always complete and readable.
// Every I/O failure throws terron::Error naming the path and the system's reason.
class VtkSeriesWriter {
 public:
  VtkSeriesWriter(std::filesystem::path directory, std::string series_name);  // creates directory
  void write_frame(double time, const ParticleFrame& particles,
                   const std::vector<SurfaceFrame>& surfaces);
  std::size_t frames_written() const { return frames_written_; }
  const std::filesystem::path& directory() const { return directory_; }
  std::filesystem::path collection_path() const;  // the .pvd
  // Continues the series of an interrupted run: takes its first `frames` frames from the .pvd
  // of the same series in `source_dir` (copying their files here unless it is this folder,
  // where the frames past them are deleted), so the next frame written is number `frames`.
  // Returns the frames taken over; on a missing or shorter series, 0 and `reason` says why.
  std::size_t continue_series(const std::filesystem::path& source_dir, std::size_t frames,
                              std::string& reason);

 private:
  struct Entry {
    double time;
    std::size_t part;
    std::string name;
    std::string file;  // relative to directory_, so the series can be moved as a whole
  };
  void write_collection() const;

  std::filesystem::path directory_;
  std::string series_;
  std::vector<Entry> entries_;
  std::size_t frames_written_ = 0;
};

// Maps a name onto [A-Za-z0-9_-] (others become '_'; empty becomes "surface") so that it is safe
// in a file name on every platform ParaView runs on.
std::string sanitise_file_stem(const std::string& name);

}  // namespace terron
