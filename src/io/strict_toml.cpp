#include "io/strict_toml.hpp"

#include <charconv>
#include <sstream>

#include "core/error.hpp"

namespace terron {

static std::string node_text(const toml::node& n) {
  std::ostringstream os;
  if (n.is_string()) {
    os << '"' << *n.value<std::string>() << '"';
  } else if (n.is_floating_point()) {
    char buf[64];
    auto r = std::to_chars(buf, buf + sizeof buf, *n.value<double>());
    os << std::string(buf, r.ptr);
  } else
    n.visit([&](auto&& v) { os << v; });
  return os.str();
}

const toml::node& StrictTable::get(const std::string& key) const {
  const toml::node* n = t_.get(key);
  if (!n) {
    std::ostringstream os;
    os << file_ << ":" << line() << ": [" << section_ << "] is missing the required key '" << key
       << "'";
    throw Error(os.str());
  }
  return *n;
}

int StrictTable::line_of(const std::string& key) const {
  const toml::node* n = t_.get(key);
  return n ? int(n->source().begin.line) : line();
}

std::string StrictTable::where(const std::string& key) const {
  std::ostringstream os;
  os << file_ << ":" << line_of(key) << ": [" << section_ << "] " << key;
  if (const toml::node* n = t_.get(key)) os << " = " << node_text(*n);
  return os.str();
}

void StrictTable::fail(const std::string& key, const std::string& what) const {
  throw Error(where(key) + ": " + what);
}

double StrictTable::number(const std::string& key) {
  const toml::node& n = get(key);
  used_.insert(key);
  if (auto v = n.value<double>(); v && (n.is_floating_point() || n.is_integer())) return *v;
  fail(key, "expected a number");
}
double StrictTable::number(const std::string& key, double fallback) {
  return has(key) ? number(key) : (used_.insert(key), fallback);
}

std::int64_t StrictTable::integer(const std::string& key, std::int64_t fallback) {
  if (!has(key)) return fallback;
  used_.insert(key);
  const toml::node& n = get(key);
  if (auto v = n.value<std::int64_t>(); v && n.is_integer()) return *v;
  fail(key, "expected an integer");
}

bool StrictTable::boolean(const std::string& key, bool fallback) {
  if (!has(key)) return fallback;
  used_.insert(key);
  const toml::node& n = get(key);
  if (auto v = n.value<bool>(); v && n.is_boolean()) return *v;
  fail(key, "expected true or false");
}

std::string StrictTable::string(const std::string& key) {
  const toml::node& n = get(key);
  used_.insert(key);
  if (auto v = n.value<std::string>(); v && n.is_string()) return *v;
  fail(key, "expected a string in quotes");
}
std::string StrictTable::string(const std::string& key, const std::string& fallback) {
  return has(key) ? string(key) : (used_.insert(key), fallback);
}

Vec3 StrictTable::vec3(const std::string& key) {
  const toml::node& n = get(key);
  used_.insert(key);
  const toml::array* a = n.as_array();
  if (!a || a->size() != 3) fail(key, "expected an array of 3 numbers, like [0.0, 0.0, 1.0]");
  Vec3 v;
  for (int c = 0; c < 3; ++c) {
    auto x = (*a)[c].value<double>();
    if (!x || !((*a)[c].is_floating_point() || (*a)[c].is_integer()))
      fail(key, "expected an array of 3 numbers, like [0.0, 0.0, 1.0]");
    v[c] = *x;
  }
  if (!v.allFinite()) fail(key, "expected finite numbers");
  return v;
}
Vec3 StrictTable::vec3(const std::string& key, const Vec3& fallback) {
  return has(key) ? vec3(key) : (used_.insert(key), fallback);
}

std::vector<std::string> StrictTable::strings(const std::string& key) {
  std::vector<std::string> out;
  if (!has(key)) return out;
  used_.insert(key);
  const toml::array* a = get(key).as_array();
  if (!a) fail(key, "expected an array of strings, like [\"a\", \"b\"]");
  for (const auto& e : *a) {
    auto s = e.value<std::string>();
    if (!s || !e.is_string()) fail(key, "expected an array of strings, like [\"a\", \"b\"]");
    out.push_back(*s);
  }
  return out;
}

StrictTable StrictTable::table(const std::string& key) {
  const toml::node& n = get(key);
  used_.insert(key);
  const toml::table* t = n.as_table();
  if (!t) fail(key, "expected a table [" + (section_.empty() ? key : section_ + "." + key) + "]");
  return StrictTable(*t, file_, section_.empty() ? key : section_ + "." + key);
}

std::vector<StrictTable> StrictTable::array_of_tables(const std::string& key) {
  std::vector<StrictTable> out;
  if (!has(key)) return out;
  used_.insert(key);
  const toml::array* a = get(key).as_array();
  if (!a) fail(key, "expected an array of tables [[" + key + "]]");
  for (const auto& e : *a) {
    const toml::table* t = e.as_table();
    if (!t) fail(key, "expected an array of tables [[" + key + "]]");
    out.emplace_back(*t, file_, section_.empty() ? key : section_ + "." + key);
  }
  return out;
}

void StrictTable::finish() const {
  for (auto&& [k, v] : t_) {
    const std::string key(k.str());
    if (used_.count(key)) continue;
    std::ostringstream os;
    os << file_ << ":" << v.source().begin.line << ": unknown key '" << key << "'";
    os << (section_.empty() ? std::string(" at the top level") : " in [" + section_ + "]");
    os << " (a typo? see scenarios/README.md for the keys of each section)";
    throw Error(os.str());
  }
}

}  // namespace terron
