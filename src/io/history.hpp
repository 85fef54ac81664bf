// CSV history of scalar probes: one row per output time with energies,
// contact and bond counts, and each wall's position and reaction force.
#pragma once
#include <cstdio>
#include <string>

#include "world/world.hpp"

namespace terron {

// The header line (with its newline) of a history for this world's walls and tools.
std::string history_header(const World& w);

class HistoryWriter {
 public:
  // Writes the header, then `earlier_rows` (the rows of an interrupted run this one continues).
  HistoryWriter(const std::string& path, const World& w, const std::string& earlier_rows = "");
  // Puts every row written so far on disk (before a checkpoint, so that a run killed after
  // the checkpoint still has the rows up to it).
  void flush();
  ~HistoryWriter();
  void write(const World& w, int stage);
  void close();

 private:
  std::string path_;
  std::FILE* f_ = nullptr;
};

}  // namespace terron
