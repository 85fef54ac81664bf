// The layering of src/ (CMakeLists.txt: one library per layer): the folders'
// #include "folder/..." graph has no cycle, each folder includes only folders
// of lower layers, no library header includes a heavy library (HDF5, assimp,
// FCL, CGAL, VTK: they stay PRIVATE to the .cpp files that use them), and
// only the CLI (src/app) knows the source tree's location. Reads the sources
// as text under TERRON_SOURCE_DIR; links no layer.
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

using Graph = std::map<std::string, std::set<std::string>>;

const fs::path kSrc = fs::path(TERRON_SOURCE_DIR) / "src";

// The layers, lowest first: a folder may include its own files and those of
// folders in lower layers only (CMakeLists.txt links the same way).
const std::map<std::string, int> kLayer = {
    {"core", 0},  {"particles", 1}, {"contact", 1},   {"geometry", 1}, {"broadphase", 2},
    {"world", 3}, {"io", 4},        {"run", 5},       {"lab", 6},      {"calibrate", 7},
    {"tillage", 7}, {"app", 8}};

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<fs::path> sources() {
  std::vector<fs::path> v;
  for (const auto& e : fs::recursive_directory_iterator(kSrc)) {
    const auto ext = e.path().extension();
    if (e.is_regular_file() && (ext == ".cpp" || ext == ".hpp")) v.push_back(e.path());
  }
  std::sort(v.begin(), v.end());
  return v;
}

std::string folder_of(const fs::path& p) { return fs::relative(p, kSrc).begin()->string(); }

// Every #include line of the file (the text between the quotes or brackets).
std::vector<std::string> includes(const fs::path& p) {
  static const std::regex re(R"(^\s*#\s*include\s*["<]([^">]+)[">])");
  std::vector<std::string> v;
  std::istringstream in(read(p));
  std::smatch m;
  for (std::string line; std::getline(in, line);)
    if (std::regex_search(line, m, re)) v.push_back(m[1]);
  return v;
}

// folder -> the other folders its files include ("folder/file.hpp").
Graph folder_graph() {
  Graph g;
  for (const auto& p : sources()) {
    const std::string from = folder_of(p);
    g[from];
    for (const auto& inc : includes(p)) {
      const auto slash = inc.find('/');
      if (slash == std::string::npos) continue;
      const std::string to = inc.substr(0, slash);
      if (to != from && fs::is_directory(kSrc / to)) g[from].insert(to);
    }
  }
  return g;
}

// A cycle of g as "a -> b -> a", or "" when g is acyclic (depth-first search).
std::string find_cycle(const Graph& g) {
  std::map<std::string, int> state;  // 0 unseen, 1 on the path, 2 done
  std::vector<std::string> path;
  std::string found;
  std::function<bool(const std::string&)> visit = [&](const std::string& n) {
    state[n] = 1;
    path.push_back(n);
    const auto it = g.find(n);
    if (it != g.end())
      for (const auto& m : it->second) {
        if (state[m] == 1) {
          auto start = std::find(path.begin(), path.end(), m);
          for (auto q = start; q != path.end(); ++q) found += *q + " -> ";
          found += m;
          return true;
        }
        if (state[m] == 0 && visit(m)) return true;
      }
    path.pop_back();
    state[n] = 2;
    return false;
  };
  for (const auto& [n, _] : g)
    if (state[n] == 0 && visit(n)) return found;
  return "";
}

TEST(Layering, CycleFinderFindsAKnownCycleAndNoneInAChain) {
  EXPECT_EQ(find_cycle({{"a", {"b"}}, {"b", {"c"}}, {"c", {}}}), "");
  EXPECT_EQ(find_cycle({{"a", {"b"}}, {"b", {"c"}}, {"c", {"a"}}}), "a -> b -> c -> a");
  EXPECT_EQ(find_cycle({{"a", {"b"}}, {"b", {"b"}}}), "b -> b");
}

TEST(Layering, EverySourceFolderHasALayer) {
  for (const auto& e : fs::directory_iterator(kSrc)) {
    if (!e.is_directory()) continue;
    EXPECT_TRUE(kLayer.count(e.path().filename().string()))
        << "src/" << e.path().filename().string()
        << " has no layer in this test nor a library in CMakeLists.txt";
  }
}

TEST(Layering, FolderIncludeGraphIsAcyclic) {
  const Graph g = folder_graph();
  ASSERT_GE(g.size(), 12u) << "the sources were not found under " << kSrc;
  EXPECT_EQ(find_cycle(g), "") << "an include cycle between src/ folders";
}

TEST(Layering, FoldersIncludeOnlyLowerLayers) {
  for (const auto& p : sources()) {
    const std::string from = folder_of(p);
    for (const auto& inc : includes(p)) {
      const std::string to = inc.substr(0, inc.find('/'));
      if (to == from || !kLayer.count(to) || !kLayer.count(from)) continue;
      EXPECT_LT(kLayer.at(to), kLayer.at(from))
          << fs::relative(p, kSrc).string() << " includes \"" << inc
          << "\", a folder of the same or a higher layer";
    }
  }
}

// A header included only by its own folder's files is that folder's private
// implementation (io/checkpoint_hdf5.hpp behind checkpoint.cpp): it may name
// the library the folder links privately.
bool private_to_its_folder(const fs::path& header) {
  const std::string name = fs::relative(header, kSrc).string();
  for (const auto& p : sources())
    for (const auto& inc : includes(p))
      if (inc == name && folder_of(p) != folder_of(header)) return false;
  return true;
}

TEST(Layering, LibraryHeadersIncludeNoHeavyLibrary) {
  static const std::regex heavy(R"(^(H5|hdf5|assimp/|fcl/|CGAL/|vtk))");
  for (const auto& p : sources()) {
    if (p.extension() != ".hpp" || private_to_its_folder(p)) continue;
    for (const auto& inc : includes(p))
      EXPECT_FALSE(std::regex_search(inc, heavy))
          << fs::relative(p, kSrc).string() << " includes <" << inc
          << ">: its users would need that library's headers (forward-declare, or a pimpl)";
  }
}

TEST(Layering, OnlyTheCliKnowsTheSourceTree) {
  for (const auto& p : sources()) {
    if (folder_of(p) == "app") continue;
    EXPECT_EQ(read(p).find("TERRON_SOURCE_ROOT"), std::string::npos)
        << fs::relative(p, kSrc).string()
        << " uses TERRON_SOURCE_ROOT: the library gets the figure maker from the CLI";
  }
}

}  // namespace
