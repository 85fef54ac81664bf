// A number as messages print it: 6 significant digits, %g style (what an
// ostream writes by default), so every "got ... allowed ..." reads the same.
#pragma once
#include <cstdio>
#include <string>

namespace terron {

inline std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

}  // namespace terron
