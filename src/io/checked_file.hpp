// Writing a result file so that a failed write is never mistaken for a
// finished one: every step (write, flush to disk, close, rename) is checked,
// and a failure throws terron::Error naming the file and the system's reason
// ("File too large", "No space left on device"), so the run stops before
// anything is published.
#pragma once
#include <filesystem>
#include <string>

namespace terron {

// Writes `text` to a temporary file beside `path`, forces it to the disk and
// renames it over `path`: `path` then holds either all of `text` or whatever
// it held before (a failure removes the temporary file). Concurrent writers
// (threads, processes) never share a temporary file. Throws terron::Error
// "<path>: cannot write ... (<strerror>)".
void write_file_atomically(const std::filesystem::path& path, const std::string& text);

// ".tmp<host>-<pid>_<n>": unique per call, process and machine, so writers on
// several nodes publishing into one shared cache (an MPI job, two jobs) never
// write one temporary file (a pid alone repeats across machines).
std::string unique_temporary_suffix();

}  // namespace terron
