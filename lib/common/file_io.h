// Whole-file reads, file identities and outputs that never destroy data:
// every output is written under a temporary name beside its target and
// given the target's name only when complete, and a target that exists at
// that moment is replaced only when the caller says so, by an atomic rename.
#pragma once

#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>
#include <string_view>

#include "lib/common/status.h"

namespace samara {

/// The bytes of `path`. NOT_FOUND when it does not exist, INVALID_ARGUMENT
/// when it is a directory or cannot be read; the message names the path and
/// the system's reason. Files larger than `max_bytes` are refused
/// (OUT_OF_RANGE) so a wrong argument cannot exhaust memory.
Result<std::string> ReadFileToString(const std::string& path,
                                     std::size_t max_bytes = std::size_t{1} << 30);

/// What a file is, by device and inode (symlinks followed): two paths name
/// the same file exactly when their identities are equal, whatever the
/// spelling ("./x" and "x"), symlinks and hard links included.
struct FileIdentity {
  uint64_t device = 0;
  uint64_t inode = 0;
  bool regular = false;  ///< a regular file (not a device, FIFO or socket)
  bool directory = false;
  friend bool operator==(const FileIdentity& a, const FileIdentity& b) {
    return a.device == b.device && a.inode == b.inode;
  }
};

/// The identity of `path`, or nullopt when nothing (or a dangling symlink)
/// is there.
std::optional<FileIdentity> IdentifyFile(const std::string& path);

/// True when the name `path` exists, a dangling symlink included.
bool NameExists(const std::string& path);

/// The directory part of `path` ("." when there is none).
std::string DirectoryOf(const std::string& path);

/// What the final write of an output does when its name exists then.
enum class ExistingOutput {
  kRefuse,   ///< fail (FAILED_PRECONDITION, "exists; pass --force"); the file is untouched
  kReplace,  ///< replace it by an atomic rename (a device or FIFO is written in place)
};

/// FAILED_PRECONDITION "PATH: exists; pass --force to replace it".
Status ExistsError(const std::string& path);

/// A new output file: written under a temporary name in the directory of
/// its target (symlinks resolved, so a link to a file keeps pointing at
/// the new one) and given the target's name by Commit() or Publish().
/// A reader sees the old file or the complete new one; a failure or a
/// destruction before Commit() removes the temporary file; with kRefuse the
/// name is taken with renameat2(RENAME_NOREPLACE) (link() where the file
/// system lacks it), so a file that appeared meanwhile is never replaced.
class PendingFile {
 public:
  /// Creates the temporary file. INVALID_ARGUMENT when `path` is a
  /// directory, NOT_FOUND when its directory does not exist.
  static Result<PendingFile> Create(const std::string& path);
  PendingFile(PendingFile&& other) noexcept;
  PendingFile& operator=(PendingFile&& other) noexcept;
  PendingFile(const PendingFile&) = delete;
  PendingFile& operator=(const PendingFile&) = delete;
  ~PendingFile();

  const std::string& path() const { return path_; }
  const std::string& temp_path() const { return temp_; }
  int fd() const { return fd_; }
  /// A buffered stream on fd() (created on first use, owned here).
  std::FILE* stream();

  Status Write(std::string_view bytes);
  /// Flushes and syncs the data, gives it its name (Publish) and closes it.
  Status Commit(ExistingOutput existing);
  /// Gives the temporary file its name and keeps it open, so a long
  /// recording can go on writing into the same file under its final name.
  Status Publish(ExistingOutput existing);
  /// Closes and removes the temporary file (nothing is named).
  void Discard();
  /// Closes the temporary file and leaves it where it is, unnamed (what a
  /// failed recording wrote, kept apart from the file it was to replace);
  /// returns its path.
  std::string KeepAsTemporary();
  bool published() const { return published_; }

 private:
  PendingFile(std::string path, std::string temp, int fd)
      : path_(std::move(path)), temp_(std::move(temp)), fd_(fd) {}
  std::string path_;
  std::string temp_;
  int fd_ = -1;
  std::FILE* stream_ = nullptr;
  bool published_ = false;
};

/// Writes `contents` as a new output `path` (see PendingFile). An existing
/// device or FIFO (e.g. /dev/stdout) is written in place when `existing`
/// is kReplace; a directory is refused.
Status WriteOutputFile(const std::string& path, std::string_view contents, ExistingOutput existing);

/// WriteOutputFile(path, contents, kReplace): a reader sees the old file or
/// the complete new one and a failure never leaves a half-written file.
Status WriteFileAtomically(const std::string& path, std::string_view contents);

}  // namespace samara
