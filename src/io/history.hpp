// CSV history of scalar probes: one row per output time with energies,
// contact and bond counts, and each wall's position and reaction force.
#pragma once
#include <cstdio>
#include <string>

#include "world/world.hpp"

namespace terron {

class HistoryWriter {
 public:
  HistoryWriter(const std::string& path, const World& w);  // writes the header
  ~HistoryWriter();
  void write(const World& w, int stage);
  void close();

 private:
  std::string path_;
  std::FILE* f_ = nullptr;
};

}  // namespace terron
