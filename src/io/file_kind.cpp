#include "io/file_kind.hpp"

#include "core/error.hpp"
#include "io/strict_toml.hpp"

namespace terron {

FileKind file_kind(const std::string& path) {
  const toml::table root = parse_toml(slurp_file(path, "file"), path);
  struct Key {
    const char* key;
    FileKind kind;
  };
  static const Key keys[] = {{"calibrate", FileKind::calibration},
                             {"till", FileKind::tillage},
                             {"test", FileKind::lab}};
  const Key* found = nullptr;
  for (const Key& k : keys)
    if (root.contains(k.key)) {
      if (found)
        throw Error(path + ": has both `" + found->key + "` and `" + k.key +
                    "` at the top level; a file is one kind (calibrate, till, test or a scenario's "
                    "name)");
      found = &k;
    }
  return found ? found->kind : FileKind::scenario;
}

const char* file_kind_name(FileKind k) {
  switch (k) {
    case FileKind::calibration:
      return "a calibration file (top-level `calibrate = ...`)";
    case FileKind::tillage:
      return "a tillage file (top-level `till = ...`)";
    case FileKind::lab:
      return "a lab file (top-level `test = ...`)";
    default:
      return "a scenario file";
  }
}

}  // namespace terron
