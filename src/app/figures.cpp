#include "app/figures.hpp"

#include <sys/wait.h>

#include <cstdio>

#include "core/error.hpp"

namespace fs = std::filesystem;

namespace terron {

namespace {

constexpr int kWriteFailed = 75;  // tools/plot_common.py WRITE_FAILED

}  // namespace

void make_figures(const fs::path& folder, const std::string& script, const std::string& what) {
  // Debian's python3-matplotlib belongs to /usr/bin/python3, which may not be
  // the python3 first on PATH.
  const std::string python = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  const std::string cmd = python + " \"" +
                          (fs::path(TERRON_SOURCE_ROOT) / "tools" / script).string() + "\" \"" +
                          folder.string() + "\"";
  // The script's messages are read rather than passed through, so that a
  // failed write's can go into the error.
  std::FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  std::string out;
  int code = -1;
  if (p != nullptr) {
    char buf[4096];
    for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
    const int status = ::pclose(p);
    if (status != -1 && WIFEXITED(status)) code = WEXITSTATUS(status);
  }
  if (code == kWriteFailed) {
    while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
    throw Error(out.empty() ? folder.string() + ": a figure could not be written" : out);
  }
  std::fputs(out.c_str(), stderr);
  if (code != 0)
    std::fprintf(stderr, "terron: warning: %s could not be made (%s)\n", what.c_str(), cmd.c_str());
}

}  // namespace terron
