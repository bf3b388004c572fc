#include "lib/common/file_io.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <vector>

#include <fmt/format.h>

namespace samara {
namespace {

std::string ErrnoText(int error) { return std::strerror(error); }

// The directory part of `path` ("." when there is none), where the
// temporary file must live for rename() to be atomic.
std::string DirectoryOf(const std::string& path) {
  const auto slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

}  // namespace

Result<std::string> ReadFileToString(const std::string& path, std::size_t max_bytes) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    const int error = errno;
    if (error == ENOENT) return NotFoundError(fmt::format("{}: no such file", path));
    return InvalidArgumentError(fmt::format("{}: cannot open: {}", path, ErrnoText(error)));
  }
  struct stat info {};
  if (::fstat(fd, &info) != 0 || S_ISDIR(info.st_mode)) {
    ::close(fd);
    return InvalidArgumentError(fmt::format("{}: is a directory, not a file", path));
  }
  std::string contents;
  char buffer[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, buffer, sizeof(buffer));
    if (n < 0) {
      if (errno == EINTR) continue;
      const int error = errno;
      ::close(fd);
      return InvalidArgumentError(fmt::format("{}: cannot read: {}", path, ErrnoText(error)));
    }
    if (n == 0) break;
    if (contents.size() + static_cast<std::size_t>(n) > max_bytes) {
      ::close(fd);
      return OutOfRangeError(fmt::format("{}: larger than {} bytes", path, max_bytes));
    }
    contents.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(fd);
  return contents;
}

Status WriteFileAtomically(const std::string& path, std::string_view contents) {
  if (path.empty()) return InvalidArgumentError("empty output file name");
  std::string pattern = path + ".tmp.XXXXXX";
  std::vector<char> name(pattern.begin(), pattern.end());
  name.push_back('\0');
  const int fd = ::mkstemp(name.data());
  if (fd < 0) {
    const int error = errno;
    return NotFoundError(fmt::format("{}: cannot create a file in '{}': {}", path,
                                     DirectoryOf(path), ErrnoText(error)));
  }
  const std::string temp(name.data());
  auto fail = [&](const char* what, int error) {
    ::close(fd);
    ::unlink(temp.c_str());
    return InvalidArgumentError(fmt::format("{}: {}: {}", path, what, ErrnoText(error)));
  };
  std::size_t written = 0;
  while (written < contents.size()) {
    const ssize_t n = ::write(fd, contents.data() + written, contents.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      return fail("cannot write", errno);
    }
    written += static_cast<std::size_t>(n);
  }
  // mkstemp creates 0600; an output file should be readable like any other.
  // (Reading the umask would need umask(), which is not thread-safe.)
  ::fchmod(fd, 0644);
  if (::fsync(fd) != 0) return fail("cannot flush", errno);
  if (::close(fd) != 0) {
    const int error = errno;
    ::unlink(temp.c_str());
    return InvalidArgumentError(fmt::format("{}: cannot close: {}", path, ErrnoText(error)));
  }
  if (::rename(temp.c_str(), path.c_str()) != 0) {
    const int error = errno;
    ::unlink(temp.c_str());
    return InvalidArgumentError(fmt::format("{}: cannot replace: {}", path, ErrnoText(error)));
  }
  return Status::Ok();
}

}  // namespace samara
