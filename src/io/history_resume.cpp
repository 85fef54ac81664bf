#include "io/history_resume.hpp"

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace terron {

namespace {

std::size_t column_count(const std::string& line) {
  return std::size_t(std::count(line.begin(), line.end(), ',')) + 1;
}

// The step column (the second) of a row; false when it is not a whole number.
bool row_step(const std::string& row, std::int64_t& step) {
  const std::size_t a = row.find(',');
  if (a == std::string::npos) return false;
  const char* begin = row.c_str() + a + 1;
  char* end = nullptr;
  step = std::strtoll(begin, &end, 10);
  return end != begin && *end == ',';
}

}  // namespace

EarlierHistory read_history_through_step(const std::string& csv,
                                         const std::string& expected_header,
                                         std::int64_t last_step) {
  EarlierHistory h;
  std::ifstream in(csv, std::ios::binary);
  if (!in) {
    h.reason = csv + " not found";
    return h;
  }
  std::stringstream all;
  all << in.rdbuf();
  const std::string text = all.str();
  if (text.compare(0, expected_header.size(), expected_header) != 0) {
    h.reason = csv + " has another header (another scenario's walls or tools)";
    return h;
  }
  const std::size_t columns = column_count(expected_header.substr(0, expected_header.size() - 1));
  std::size_t pos = expected_header.size();
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) break;  // the last row was cut short
    const std::string row = text.substr(pos, nl - pos);
    std::int64_t step = 0;
    if (column_count(row) != columns || !row_step(row, step) || step > last_step) break;
    h.rows += row;
    h.rows += '\n';
    ++h.count;
    pos = nl + 1;
  }
  return h;
}

}  // namespace terron
