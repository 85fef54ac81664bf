// VtkSeriesWriter::continue_series: a resumed run's ParaView series goes on
// from the interrupted one's instead of starting again at frame 0.
#include <charconv>
#include <fstream>
#include <regex>
#include <sstream>

#include "core/error.hpp"
#include "io/vtk_writer.hpp"

namespace fs = std::filesystem;

namespace terron {

std::size_t VtkSeriesWriter::continue_series(const fs::path& source_dir, std::size_t frames,
                                             std::string& reason) {
  const fs::path pvd = source_dir / collection_path().filename();
  std::ifstream in(pvd);
  if (!in) {
    reason = pvd.string() + " not found";
    return 0;
  }
  // Our own .pvd: one DataSet line per part of a frame, part 0 (the particles) first.
  static const std::regex dataset(
      R"re(<DataSet timestep="([^"]*)" group="" part="(\d+)" name="([^"]*)" file="([^"]*)"/>)re");
  std::vector<Entry> kept;
  std::size_t frame_count = 0;
  for (std::string line; std::getline(in, line);) {
    std::smatch m;
    if (!std::regex_search(line, m, dataset)) continue;
    const std::size_t part = std::stoul(m[2].str());
    if (part == 0 && ++frame_count > frames) break;
    double time = 0;
    const std::string t = m[1].str();
    std::from_chars(t.data(), t.data() + t.size(), time);
    kept.push_back({time, part, m[3].str(), m[4].str()});
  }
  if (frame_count < frames) {
    reason = pvd.string() + " lists " + std::to_string(frame_count) + " frames, the checkpoint " +
             std::to_string(frames);
    return 0;
  }
  std::error_code ec;
  const bool same_folder = fs::equivalent(source_dir, directory_, ec);
  if (!same_folder) {
    for (const Entry& e : kept) {
      fs::copy_file(source_dir / e.file, directory_ / e.file,
                    fs::copy_options::overwrite_existing, ec);
      if (ec)
        throw Error("VTK output: cannot copy " + (source_dir / e.file).string() + " into " +
                    directory_.string() + " (" + ec.message() + ")");
    }
  } else {
    // Frames written after the checkpoint are written again by this run; drop them now so
    // that a run that goes another way leaves none behind.
    for (const auto& f : fs::directory_iterator(directory_, ec)) {
      const std::string name = f.path().filename().string();
      bool listed = f.path().extension() != ".vtp" || name.rfind(series_ + "_", 0) != 0;
      for (const Entry& e : kept) listed = listed || e.file == name;
      if (!listed) fs::remove(f.path(), ec);
    }
  }
  entries_ = kept;
  frames_written_ = frames;
  write_collection();
  return frames;
}

}  // namespace terron
