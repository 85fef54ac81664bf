#include "io/history.hpp"

#include <cerrno>
#include <cstring>

#include "core/error.hpp"

namespace terron {

std::string history_header(const World& w) {
  std::string h =
      "time_s,step,stage,particles,contacts,bonds,kinetic_energy_J,"
      "rotational_energy_J,elastic_energy_J";
  for (const auto& wall : w.walls)
    for (const char* q : {"x_m", "y_m", "z_m", "fx_N", "fy_N", "fz_N"})
      h += "," + wall.name + "_" + q;
  // Tools: the reference point, the force of the particles on the tool and its torque about
  // the reference point.
  for (const auto& tool : w.tools)
    for (const char* q : {"x_m", "y_m", "z_m", "fx_N", "fy_N", "fz_N", "tx_Nm", "ty_Nm", "tz_Nm"})
      h += "," + tool.name + "_" + q;
  return h + "\n";
}

HistoryWriter::HistoryWriter(const std::string& path, const World& w,
                             const std::string& earlier_rows)
    : path_(path) {
  f_ = std::fopen(path.c_str(), "w");
  if (!f_) throw Error(path + ": cannot write the history (" + std::strerror(errno) + ")");
  const std::string header = history_header(w);
  std::fputs(header.c_str(), f_);
  std::fputs(earlier_rows.c_str(), f_);
  if (std::ferror(f_)) throw Error(path_ + ": write failed (disk full?)");
}

void HistoryWriter::flush() {
  if (f_ && std::fflush(f_) != 0)
    throw Error(path_ + ": write failed (" + std::strerror(errno) + ")");
}

HistoryWriter::~HistoryWriter() { close(); }

void HistoryWriter::close() {
  if (f_) std::fclose(f_);
  f_ = nullptr;
}

void HistoryWriter::write(const World& w, int stage) {
  if (!f_) return;
  const EnergyBreakdown e = w.energy();
  std::fprintf(f_, "%.17g,%lld,%d,%zu,%zu,%zu,%.17g,%.17g,%.17g", w.time, (long long)w.step_count,
               stage, w.p.size(), w.contact_count(), w.bond_count(), e.kinetic_translation,
               e.kinetic_rotation, e.elastic_normal + e.elastic_tangential);
  for (const auto& wall : w.walls)
    std::fprintf(f_, ",%.17g,%.17g,%.17g,%.17g,%.17g,%.17g", wall.origin.x(), wall.origin.y(),
                 wall.origin.z(), wall.force.x(), wall.force.y(), wall.force.z());
  for (const auto& t : w.tools)
    std::fprintf(f_, ",%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g", t.reference.x(),
                 t.reference.y(), t.reference.z(), t.force.x(), t.force.y(), t.force.z(),
                 t.torque.x(), t.torque.y(), t.torque.z());
  std::fprintf(f_, "\n");
  if (std::ferror(f_)) throw Error(path_ + ": write failed (disk full?)");
}

}  // namespace terron
