// Where a run writes, and the rules that keep a user's files safe from it.
//
// A run works in OUT.incomplete/ and renames it to OUT/ only once it has
// finished. Every folder terron creates for a run carries a marker file, and
// terron deletes or replaces only folders that carry it: --force replaces an
// earlier terron result, never the working folder, a cache folder, a folder
// the user made, or a file. A run's name becomes a folder name, so it must be
// a plain file name (no '/', not '.' or '..').
#pragma once
#include <string>

namespace terron {

// The marker's file name, inside every folder terron may later delete.
extern const char* const kOutputMarker;

struct OutputFolders {
  std::string final_dir, work_dir;
  bool force = false;
};

// OUT is `output_dir` or, when empty, out/<name>. Refuses (terron::Error, naming
// the path and what to do): a name that is not a plain file name; an OUT that
// is a file, that contains the working folder, or that exists without --force;
// with --force, an OUT or OUT.incomplete without terron's marker.
OutputFolders check_output_folders(const std::string& output_dir, bool force,
                                   const std::string& name);

// Empties (a marked leftover of an earlier attempt) and creates OUT.incomplete
// with its marker. Every file-system call is checked.
void prepare_work_folder(const OutputFolders& f);

// Moves the finished work folder into place. An earlier OUT (allowed by
// --force and marked) is moved aside first and deleted only after the new
// result is in place, so a failure here never leaves neither. Temporaries that
// a killed earlier attempt left in the work folder are removed first.
void publish_output(const OutputFolders& f);

// True when `name` can be used as one path component on any file system.
bool is_plain_file_name(const std::string& name);

}  // namespace terron
