// Reading back the history of an interrupted run, so that a resumed run's
// history.csv continues it instead of starting again at the restart.
#pragma once
#include <cstdint>
#include <string>

namespace terron {

struct EarlierHistory {
  std::string rows;    // complete rows with step <= the checkpoint's step, each ending in '\n'
  std::size_t count = 0;
  std::string reason;  // empty when the history was found and matches; else why it was not used
};

// The rows of `csv` up to and including `last_step`. A row cut short by a kill (no newline, or
// the wrong number of columns) and everything after it are dropped; a header other than
// `expected_header` (another scenario's walls or tools) gives no rows and a reason.
EarlierHistory read_history_through_step(const std::string& csv,
                                         const std::string& expected_header,
                                         std::int64_t last_step);

}  // namespace terron
