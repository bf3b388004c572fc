#include "lib/common/file_io.h"

#include <fcntl.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <vector>

#include <fmt/format.h>

namespace samara {
namespace {

std::string ErrnoText(int error) { return std::strerror(error); }

// Where an output to `path` really goes: the file a symlink points at, so
// the link keeps naming the data; `path` itself otherwise (also for a
// dangling link, which the final rename then treats as an existing name).
std::string ResolveTarget(const std::string& path) {
  struct stat info{};
  if (::lstat(path.c_str(), &info) != 0 || !S_ISLNK(info.st_mode)) return path;
  char resolved[PATH_MAX];
  if (::realpath(path.c_str(), resolved) == nullptr) return path;
  return resolved;
}

// A rename is durable once the directory entry is on disk.
void SyncDirectoryOf(const std::string& path) {
  const int dir = ::open(DirectoryOf(path).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir < 0) return;
  (void)::fsync(dir);
  ::close(dir);
}

Status WriteAll(int fd, std::string_view bytes, const std::string& path) {
  std::size_t written = 0;
  while (written < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + written, bytes.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      return DataLossError(fmt::format("{}: write failed: {}", path, ErrnoText(errno)));
    }
    written += static_cast<std::size_t>(n);
  }
  return Status::Ok();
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

std::optional<FileIdentity> IdentifyFile(const std::string& path) {
  struct stat info{};
  if (path.empty() || ::stat(path.c_str(), &info) != 0) return std::nullopt;
  FileIdentity id;
  id.device = static_cast<uint64_t>(info.st_dev);
  id.inode = static_cast<uint64_t>(info.st_ino);
  id.regular = S_ISREG(info.st_mode);
  id.directory = S_ISDIR(info.st_mode);
  return id;
}

bool NameExists(const std::string& path) {
  struct stat info{};
  return !path.empty() && ::lstat(path.c_str(), &info) == 0;
}

std::string DirectoryOf(const std::string& path) {
  const auto slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

Status ExistsError(const std::string& path) {
  return FailedPreconditionError(path + ": exists; pass --force to replace it");
}

Result<PendingFile> PendingFile::Create(const std::string& path) {
  if (path.empty()) return InvalidArgumentError("empty output file name");
  const std::string target = ResolveTarget(path);
  if (std::optional<FileIdentity> id = IdentifyFile(target); id && id->directory) {
    return InvalidArgumentError(fmt::format("{}: is a directory", path));
  }
  std::string pattern = target + ".tmp.XXXXXX";
  std::vector<char> name(pattern.begin(), pattern.end());
  name.push_back('\0');
  const int fd = ::mkostemp(name.data(), O_CLOEXEC);
  if (fd < 0) {
    const int error = errno;
    if (error == ENOENT || error == ENOTDIR) {
      return NotFoundError(
          fmt::format("{}: cannot create a file in '{}': the directory does not exist", path,
                      DirectoryOf(target)));
    }
    return InvalidArgumentError(fmt::format("{}: cannot create a file in '{}': {}", path,
                                            DirectoryOf(target), ErrnoText(error)));
  }
  // mkstemp creates 0600; an output file should be readable like any other.
  // (Reading the umask would need umask(), which is not thread-safe.)
  ::fchmod(fd, 0644);
  return PendingFile(target, std::string(name.data()), fd);
}

PendingFile::PendingFile(PendingFile&& other) noexcept
    : path_(std::move(other.path_)),
      temp_(std::move(other.temp_)),
      fd_(other.fd_),
      stream_(other.stream_),
      published_(other.published_) {
  other.fd_ = -1;
  other.stream_ = nullptr;
  other.temp_.clear();
}

PendingFile& PendingFile::operator=(PendingFile&& other) noexcept {
  if (this != &other) {
    Discard();
    path_ = std::move(other.path_);
    temp_ = std::move(other.temp_);
    fd_ = other.fd_;
    stream_ = other.stream_;
    published_ = other.published_;
    other.fd_ = -1;
    other.stream_ = nullptr;
    other.temp_.clear();
  }
  return *this;
}

PendingFile::~PendingFile() { Discard(); }

void PendingFile::Discard() {
  if (stream_ != nullptr) {
    std::fclose(stream_);
    stream_ = nullptr;
    fd_ = -1;
  } else if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
  if (!published_ && !temp_.empty()) ::unlink(temp_.c_str());
  temp_.clear();
}

std::string PendingFile::KeepAsTemporary() {
  std::string kept = temp_;
  if (!published_) temp_.clear();  // Discard() then unlinks nothing
  Discard();
  return kept;
}

std::FILE* PendingFile::stream() {
  if (stream_ == nullptr && fd_ >= 0) stream_ = ::fdopen(fd_, "wb");
  return stream_;
}

Status PendingFile::Write(std::string_view bytes) {
  if (fd_ < 0) return FailedPreconditionError(path_ + ": already closed");
  if (stream_ != nullptr) {
    if (std::fwrite(bytes.data(), 1, bytes.size(), stream_) != bytes.size()) {
      return DataLossError(fmt::format("{}: write failed: {}", path_, ErrnoText(errno)));
    }
    return Status::Ok();
  }
  return WriteAll(fd_, bytes, path_);
}

Status PendingFile::Publish(ExistingOutput existing) {
  if (published_) return Status::Ok();
  if (temp_.empty()) return FailedPreconditionError(path_ + ": already discarded");
  if (existing == ExistingOutput::kReplace) {
    if (::rename(temp_.c_str(), path_.c_str()) != 0) {
      return InvalidArgumentError(fmt::format("{}: cannot replace: {}", path_, ErrnoText(errno)));
    }
  } else if (::renameat2(AT_FDCWD, temp_.c_str(), AT_FDCWD, path_.c_str(), RENAME_NOREPLACE) != 0) {
    int error = errno;
    if (error == EINVAL || error == ENOSYS) {
      // No RENAME_NOREPLACE on this file system: link() also refuses an
      // existing name.
      if (::link(temp_.c_str(), path_.c_str()) == 0) {
        ::unlink(temp_.c_str());
        error = 0;
      } else {
        error = errno;
      }
    }
    if (error == EEXIST) return ExistsError(path_);
    if (error != 0) {
      return InvalidArgumentError(fmt::format("{}: cannot create: {}", path_, ErrnoText(error)));
    }
  }
  published_ = true;
  SyncDirectoryOf(path_);
  return Status::Ok();
}

Status PendingFile::Commit(ExistingOutput existing) {
  if (fd_ < 0) return FailedPreconditionError(path_ + ": already closed");
  auto fail = [&](Status s) {
    Discard();
    return s;
  };
  if (stream_ != nullptr && std::fflush(stream_) != 0) {
    return fail(DataLossError(fmt::format("{}: write failed: {}", path_, ErrnoText(errno))));
  }
  if (::fsync(fd_) != 0) {
    return fail(DataLossError(fmt::format("{}: cannot flush: {}", path_, ErrnoText(errno))));
  }
  if (Status s = Publish(existing); !s.ok()) return fail(s);
  const int close_result = stream_ != nullptr ? std::fclose(stream_) : ::close(fd_);
  const int error = errno;
  stream_ = nullptr;
  fd_ = -1;
  if (close_result != 0) {
    return DataLossError(fmt::format("{}: cannot close: {}", path_, ErrnoText(error)));
  }
  return Status::Ok();
}

Status WriteOutputFile(const std::string& path, std::string_view contents,
                       ExistingOutput existing) {
  if (path.empty()) return InvalidArgumentError("empty output file name");
  if (std::optional<FileIdentity> id = IdentifyFile(path)) {
    if (id->directory) return InvalidArgumentError(fmt::format("{}: is a directory", path));
    if (!id->regular) {
      // A device or FIFO (/dev/stdout, a pipe): nothing there to replace.
      const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
      if (fd < 0) {
        return InvalidArgumentError(fmt::format("{}: cannot open: {}", path, ErrnoText(errno)));
      }
      Status s = WriteAll(fd, contents, path);
      ::close(fd);
      return s;
    }
  }
  Result<PendingFile> file = PendingFile::Create(path);
  if (!file.ok()) return file.status();
  SAMARA_RETURN_IF_ERROR(file->Write(contents));
  return file->Commit(existing);
}

Status WriteFileAtomically(const std::string& path, std::string_view contents) {
  return WriteOutputFile(path, contents, ExistingOutput::kReplace);
}

}  // namespace samara
