// A TOML table that remembers which keys were read, so that any key left over
// (a typo, a key from another section) is an error with file, line and key.
#pragma once
#include <toml++/toml.h>

#include <set>
#include <string>
#include <vector>

#include "core/types.hpp"

namespace terron {

class StrictTable {
 public:
  StrictTable(const toml::table& t, std::string file, std::string section)
      : t_(t), file_(std::move(file)), section_(std::move(section)) {}

  bool has(const std::string& key) const { return t_.contains(key); }
  // Marks a key read by other means (an array of numbers, read from the node).
  void touch(const std::string& key) { used_.insert(key); }
  double number(const std::string& key, double fallback);
  double number(const std::string& key);  // required
  // number() refuses inf and nan; these accept +-inf (for keys where it means "none").
  double number_allowing_inf(const std::string& key, double fallback);
  double number_allowing_inf(const std::string& key);
  // Any number, inf and nan included: for values whose own check refuses
  // them with what is allowed (a material's properties, check_material).
  double any_number(const std::string& key, double fallback);
  std::int64_t integer(const std::string& key, std::int64_t fallback);
  bool boolean(const std::string& key, bool fallback);
  std::string string(const std::string& key, const std::string& fallback);
  std::string string(const std::string& key);  // required
  Vec3 vec3(const std::string& key, const Vec3& fallback);
  Vec3 vec3(const std::string& key);
  std::vector<std::string> strings(const std::string& key);
  StrictTable table(const std::string& key);  // required sub-table
  std::vector<StrictTable> array_of_tables(const std::string& key);
  // Throws for the first key that was never read (with the nearest read key).
  void finish() const;
  // Throws for the first key (by line) not in `known`, before anything is
  // read: a misspelt section is then reported as unknown, not as the section
  // it was meant to be missing.
  void refuse_unknown(const std::vector<std::string>& known) const;

  int line() const { return int(t_.source().begin.line); }
  int line_of(const std::string& key) const;
  // "file:line: [section] key = value: " prefix for value errors.
  std::string where(const std::string& key) const;
  [[noreturn]] void fail(const std::string& key, const std::string& what) const;
  const std::string& file() const { return file_; }
  const std::string& section() const { return section_; }

 private:
  [[noreturn]] void unknown_key(const std::string& key, const toml::node& v,
                                const std::vector<std::string>& known) const;
  const toml::node& get(const std::string& key) const;
  const toml::table& t_;
  std::string file_, section_;
  std::set<std::string> used_;
};

// The whole of the file at path, read as the `what` (e.g. "lab file") it should be:
// throws terron::Error naming it when it is a folder, missing or unreadable.
std::string slurp_file(const std::string& path, const char* what);
// The TOML text parsed; a syntax error is terron::Error "path:line: not valid TOML: ...".
toml::table parse_toml(const std::string& text, const std::string& path);

// " (did you mean 'x'?)" for the nearest of `known` within a few edits, else "".
std::string did_you_mean(const std::string& key, const std::vector<std::string>& known);

}  // namespace terron
