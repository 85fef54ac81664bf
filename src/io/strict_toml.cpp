#include "io/strict_toml.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.hpp"

namespace terron {

// Values are echoed in messages, but never whole: a 10-million-number array
// would otherwise be 90 MB of stderr.
static constexpr std::size_t kEchoLimit = 80;

static std::string shortened(const std::string& text) {
  if (text.size() <= kEchoLimit) return text;
  return text.substr(0, kEchoLimit) + "... (" + std::to_string(text.size()) + " characters)";
}

static std::string full_node_text(const toml::node& n);

static std::string node_text(const toml::node& n) {
  if (const toml::array* a = n.as_array()) {
    // Entry by entry, stopping at the limit: printing a huge array whole only
    // to cut it would cost its whole size first.
    std::string text = "[";
    for (std::size_t k = 0; k < a->size(); ++k) {
      if (text.size() > kEchoLimit)
        return text + "... ] (" + std::to_string(a->size()) + " entries)";
      text += (k ? ", " : " ") + node_text(*a->get(k));
    }
    return shortened(text + " ]");
  }
  return shortened(full_node_text(n));
}

static std::string full_node_text(const toml::node& n) {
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
    os << file_ << ":" << line() << ": "
       << (section_.empty() ? std::string("the file") : "[" + section_ + "]")
       << " is missing the required key '" << key << "'";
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
  os << file_ << ":" << line_of(key) << ": ";
  if (!section_.empty()) os << "[" << section_ << "] ";
  os << key;
  if (const toml::node* n = t_.get(key)) os << " = " << node_text(*n);
  return os.str();
}

void StrictTable::fail(const std::string& key, const std::string& what) const {
  throw Error(where(key) + ": " + what);
}

double StrictTable::number(const std::string& key) {
  const double v = number_allowing_inf(key);
  // No key means infinity or not-a-number: `duration = inf` would run forever
  // and a NaN stiffness poisons every force it touches.
  if (!std::isfinite(v)) fail(key, "expected a finite number (inf and nan are not allowed here)");
  return v;
}
double StrictTable::number(const std::string& key, double fallback) {
  return has(key) ? number(key) : (used_.insert(key), fallback);
}

double StrictTable::number_allowing_inf(const std::string& key) {
  const toml::node& n = get(key);
  used_.insert(key);
  if (auto v = n.value<double>(); v && (n.is_floating_point() || n.is_integer())) {
    if (std::isnan(*v)) fail(key, "expected a number (nan is not allowed)");
    return *v;
  }
  fail(key, "expected a number");
}
double StrictTable::number_allowing_inf(const std::string& key, double fallback) {
  return has(key) ? number_allowing_inf(key) : (used_.insert(key), fallback);
}

double StrictTable::any_number(const std::string& key, double fallback) {
  if (!has(key)) return used_.insert(key), fallback;
  const toml::node& n = get(key);
  used_.insert(key);
  if (auto v = n.value<double>(); v && (n.is_floating_point() || n.is_integer())) return *v;
  fail(key, "expected a number");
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

namespace {

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] != b[j - 1] ? 1 : 0)});
      diag = up;
    }
  }
  return row[b.size()];
}

}  // namespace

std::string did_you_mean(const std::string& key, const std::vector<std::string>& known) {
  std::string best;
  std::size_t best_d = std::max<std::size_t>(2, key.size() / 3) + 1;
  for (const auto& k : known) {
    const std::size_t d = edit_distance(key, k);
    if (d < best_d) best_d = d, best = k;
  }
  return best.empty() ? std::string() : " (did you mean '" + best + "'?)";
}

void StrictTable::unknown_key(const std::string& key, const toml::node& v,
                              const std::vector<std::string>& known) const {
  std::ostringstream os;
  const bool section = v.is_table() && section_.empty();  // a nested table is a key's value
  os << file_ << ":" << v.source().begin.line << ": unknown " << (section ? "section" : "key")
     << " '" << shortened(key) << "'";
  os << (section_.empty() ? std::string(" at the top level") : " in [" + section_ + "]");
  const std::string hint = did_you_mean(key, known);
  os << (hint.empty() ? " (a typo? see scenarios/README.md for the keys of each section)" : hint);
  throw Error(os.str());
}

void StrictTable::refuse_unknown(const std::vector<std::string>& known) const {
  // The first unknown key in the file, so that a misspelt section is reported
  // as such before the section it was meant to be is reported missing.
  const toml::node* first = nullptr;
  std::string first_key;
  for (auto&& [k, v] : t_) {
    const std::string key(k.str());
    if (std::find(known.begin(), known.end(), key) != known.end()) continue;
    if (!first || v.source().begin.line < first->source().begin.line) first = &v, first_key = key;
  }
  if (first) unknown_key(first_key, *first, known);
}

void StrictTable::finish() const {
  const std::vector<std::string> known(used_.begin(), used_.end());
  for (auto&& [k, v] : t_) {
    const std::string key(k.str());
    if (!used_.count(key)) unknown_key(key, v, known);
  }
}

std::string slurp_file(const std::string& path, const char* what) {
  // A folder opens as a stream of nothing, and would then be reported as a
  // file without its keys.
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw Error(path + ": is a folder, not the " + what + " (a TOML file) it should be");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open the " + what + " (missing or unreadable)");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

toml::table parse_toml(const std::string& text, const std::string& path) {
  try {
    return toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    throw Error(path + ":" + std::to_string(e.source().begin.line) +
                ": not valid TOML: " + std::string(e.description()));
  }
}

}  // namespace terron
