#include "run/output_folders.hpp"

#include <filesystem>
#include <fstream>
#include <regex>
#include <system_error>
#include <vector>

#include "core/error.hpp"

namespace fs = std::filesystem;

namespace terron {

const char* const kOutputMarker = ".terron-output";

namespace {

// The canonical form of a path that may not exist yet, for comparisons only:
// the messages keep the path as the user wrote it.
fs::path canonical_for_comparison(const fs::path& p) {
  std::error_code ec;
  const fs::path abs = fs::absolute(p, ec);
  if (ec) throw Error(p.string() + ": cannot resolve the output path (" + ec.message() + ")");
  const fs::path c = fs::weakly_canonical(abs, ec);
  return ec ? abs.lexically_normal() : c;
}

// True when `inner` is `outer` or lies below it (both canonical).
bool is_within(const fs::path& inner, const fs::path& outer) {
  auto i = inner.begin();
  for (auto o = outer.begin(); o != outer.end(); ++o, ++i) {
    if (o->empty()) continue;  // a trailing separator
    if (i == inner.end() || *i != *o) return false;
  }
  return true;
}

bool has_marker(const fs::path& dir) {
  std::error_code ec;
  return fs::is_regular_file(dir / kOutputMarker, ec);
}

// A path terron may create, or replace when `force` allows it.
void check_slot(const fs::path& p, bool force, const char* what) {
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(p, ec);
  if (ec && ec != std::errc::no_such_file_or_directory)
    throw Error(std::string(what) + " " + p.string() + ": cannot be inspected (" + ec.message() +
                ")");
  if (!fs::exists(st)) return;
  if (!fs::is_directory(st))
    throw Error(std::string(what) + " " + p.string() +
                " exists and is not a folder (a file or a link): terron does not replace it; "
                "choose another folder with -o");
  if (!force)
    throw Error(std::string(what) + " " + p.string() +
                " already holds results of an earlier run; pass --force to replace them once "
                "this run has finished, or choose another folder with -o");
  if (!has_marker(p))
    throw Error(std::string(what) + " " + p.string() + " was not made by terron (it has no " +
                kOutputMarker +
                " marker), so --force will not delete it; choose another folder with -o or "
                "remove it yourself");
}

void rename_checked(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  fs::rename(from, to, ec);
  if (ec)
    throw Error("cannot rename " + from.string() + " to " + to.string() + " (" + ec.message() +
                "); the results stay in " + from.string());
}

// An empty folder (no link): what a run killed between making its work folder
// and marking it leaves behind. It holds nothing to lose.
bool is_empty_folder(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(fs::symlink_status(p, ec)) && fs::is_empty(p, ec) && !ec;
}

void remove_marked_folder(const fs::path& p) {
  if (!has_marker(p))
    throw Error(p.string() + " has no " + kOutputMarker + " marker: terron will not delete it");
  std::error_code ec;
  fs::remove_all(p, ec);
  if (ec) throw Error("cannot remove " + p.string() + " (" + ec.message() + ")");
}

}  // namespace

bool is_plain_file_name(const std::string& name) {
  if (name.empty() || name.size() > 128 || name.front() == '.' || name.front() == '-') return false;
  for (unsigned char ch : name) {
    const bool ok = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') ||
                    (ch >= '0' && ch <= '9') || ch == '.' || ch == '_' || ch == '-' || ch == '+';
    if (!ok) return false;
  }
  return true;
}

OutputFolders check_output_folders(const std::string& output_dir, bool force,
                                   const std::string& name) {
  if (output_dir.empty() && !is_plain_file_name(name))
    throw Error("name = \"" + name.substr(0, 80) +
                "\" cannot name the output folder out/<name>: expected a plain file name of 1 to "
                "128 letters, digits, '.', '_', '-' or '+', not starting with '.' or '-'");
  fs::path out = output_dir.empty() ? fs::path("out") / name : fs::path(output_dir);
  out = out.lexically_normal();
  if (!out.has_filename() && out.has_parent_path()) out = out.parent_path();  // "dir/" -> "dir"
  const fs::path canonical = canonical_for_comparison(out);
  std::error_code ec;
  const fs::path cwd = canonical_for_comparison(fs::current_path(ec));
  if (out.empty() || is_within(cwd, canonical))
    throw Error("output folder " + (out.empty() ? std::string("''") : out.string()) +
                " is or contains the working folder " + cwd.string() +
                ": terron writes a run into a folder of its own; choose one with -o");
  OutputFolders f;
  f.final_dir = out.string();
  f.work_dir = out.string() + ".incomplete";
  f.force = force;
  check_slot(out, force, "output folder");
  // A leftover work folder is always replaced (it never was a result), but only if terron made it
  // (or it is empty).
  if (!is_empty_folder(f.work_dir)) check_slot(f.work_dir, true, "work folder");
  return f;
}

void prepare_work_folder(const OutputFolders& f) {
  const fs::path work = f.work_dir;
  std::error_code ec;
  if (fs::exists(fs::symlink_status(work, ec)) && !is_empty_folder(work)) {
    check_slot(work, true, "work folder");
    remove_marked_folder(work);
  }
  fs::create_directories(work, ec);
  if (ec) throw Error("cannot create the work folder " + work.string() + " (" + ec.message() + ")");
  std::ofstream marker(work / kOutputMarker);
  marker << "This folder was written by terron. terron run/calibrate --force may replace it.\n";
  marker.close();
  if (!marker) throw Error((work / kOutputMarker).string() + ": cannot write");
}

// A run killed while writing a file leaves its temporary (checked_file's NAME.tmpHOST-PID_N, the
// VTK series' NAME.tmp) in the work folder, and the rerun that finishes the folder has other
// names for its own: at publishing every write has been renamed into place, so any temporary
// left is such a leftover, and it would be published as junk beside the results.
void remove_stale_temporaries(const fs::path& work) {
  static const std::regex temporary(R"(.*\.tmp([^/]*-[0-9]+_[0-9]+)?)");
  std::vector<fs::path> stale;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(work, ec); !ec && it != fs::end(it);
       it.increment(ec))
    if (it->is_regular_file(ec) && std::regex_match(it->path().filename().string(), temporary))
      stale.push_back(it->path());
  if (ec) throw Error(work.string() + ": cannot list the work folder (" + ec.message() + ")");
  for (const fs::path& p : stale)
    if (!fs::remove(p, ec) && ec)
      throw Error(p.string() + ": cannot remove a leftover temporary (" + ec.message() + ")");
}

void publish_output(const OutputFolders& f) {
  const fs::path out = f.final_dir, work = f.work_dir;
  if (!has_marker(work)) throw Error(work.string() + ": the work folder lost its marker");
  remove_stale_temporaries(work);
  // The folder may have appeared while the run went on: check it again.
  check_slot(out, f.force, "output folder");
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(out, ec))) {
    rename_checked(work, out);
    return;
  }
  const fs::path aside = out.string() + ".replaced";
  check_slot(aside, true, "folder");
  if (fs::exists(fs::symlink_status(aside, ec))) remove_marked_folder(aside);
  rename_checked(out, aside);
  rename_checked(work, out);
  remove_marked_folder(aside);
}

}  // namespace terron
