// samara key new FILE: a fresh command key for external control (rig file
// [control] key_file), 32 random bytes as 64 hex digits, readable by its
// owner only. An existing file is never replaced: a rig and its controllers
// share the key, and overwriting it would lock them out silently.
#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>

#include "apps/samara/commands.h"
#include "apps/samara/exit_codes.h"
#include "lib/bus/command_auth.h"

namespace samara::cli {
namespace {

void RunKeyNew(const std::string& path) {
  // O_EXCL with O_NOFOLLOW: never through a symlink, never over a file.
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0600);
  if (fd < 0) {
    const int err = errno;
    throw CommandError{
        fmt::format("{}: {}{}", path, std::strerror(err),
                    err == EEXIST ? " (a key file is never replaced; remove it first, and give "
                                    "every controller the new key)"
                                  : ""),
        kExitBadInput};
  }
  // The mode given to open() is narrowed by the umask only, never widened;
  // fchmod makes it exactly 0600 whatever the umask.
  const std::string text = bus::CommandKey::Generate().Hex() + "\n";
  size_t done = 0;
  int err = ::fchmod(fd, 0600) == 0 ? 0 : errno;
  while (err == 0 && done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0)
      err = n < 0 ? errno : EIO;
    else
      done += static_cast<size_t>(n);
  }
  if (err == 0 && ::fsync(fd) != 0) err = errno;
  if (::close(fd) != 0 && err == 0) err = errno;
  if (err != 0) {
    ::unlink(path.c_str());
    throw CommandError{fmt::format("{}: cannot write the key: {}", path, std::strerror(err)),
                       kExitBadInput};
  }
  std::printf(
      "wrote a new command key to %s (mode 0600); name it in the rig file's [control] key_file\n",
      path.c_str());
}

}  // namespace

void AddKeyCommand(CLI::App& app) {
  CLI::App* key =
      app.add_subcommand("key", "Command keys for external control (rig file [control] key_file)");
  key->require_subcommand(1);
  auto path = std::make_shared<std::string>();
  CLI::App* make = key->add_subcommand(
      "new",
      "Write a new random key to FILE (64 hex digits, mode 0600); never over an existing file");
  make->add_option("file", *path, "Key file to create")->required();
  make->callback([path] { RunKeyNew(*path); });
}

}  // namespace samara::cli
