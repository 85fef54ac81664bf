#include "io/checked_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>

#include "core/error.hpp"

namespace terron {

std::string unique_temporary_suffix() {
  static std::atomic<unsigned long> counter{0};
  char host[256] = {0};
  if (::gethostname(host, sizeof host - 1) != 0) host[0] = '\0';
  return ".tmp" + std::string(host) + "-" + std::to_string(long(::getpid())) + "_" +
         std::to_string(counter++);
}

namespace {

namespace fs = std::filesystem;

[[noreturn]] void fail(const fs::path& path, const std::string& what, int err) {
  throw Error(path.string() + ": cannot " + what + " (" + std::strerror(err) + ")");
}

fs::path temporary_beside(const fs::path& path) {
  return path.string() + unique_temporary_suffix();
}

// write(2) may write less than asked (signals, large buffers): loop. Returns errno or 0.
int write_all(int fd, const char* data, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    data += n;
    size -= std::size_t(n);
  }
  return 0;
}

// fsync: the data is on the disk before the rename makes it the file, so a
// crash cannot leave a renamed but empty file. A file system that cannot sync
// (EINVAL, ENOTSUP: some FUSE and network mounts) has still been written.
int sync_fd(int fd) {
  if (::fsync(fd) == 0) return 0;
  const int err = errno;
  return err == EINVAL || err == ENOTSUP || err == ENOSYS ? 0 : err;
}

}  // namespace

void write_file_atomically(const fs::path& path, const std::string& text) {
  const fs::path tmp = temporary_beside(path);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0) fail(path, "create the temporary file " + tmp.string(), errno);
  const std::string bytes = "its " + std::to_string(text.size()) + " bytes";
  int err = write_all(fd, text.data(), text.size());
  std::string step = "write " + bytes;
  if (err == 0 && (err = sync_fd(fd)) != 0) step = "flush " + bytes + " to the disk";
  // close can report a failed write of an NFS-like file system too.
  if (::close(fd) != 0 && err == 0) err = errno, step = "close it";
  if (err == 0 && std::rename(tmp.c_str(), path.c_str()) != 0) {
    err = errno;
    ::unlink(tmp.c_str());
    fail(path, "rename " + tmp.string() + " to it", err);
  }
  if (err != 0) {
    ::unlink(tmp.c_str());
    fail(path, step, err);
  }
}

}  // namespace terron
