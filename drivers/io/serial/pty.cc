#include "drivers/io/serial/pty.h"

#include <fcntl.h>
#include <stdlib.h>
#include <unistd.h>

#include <cerrno>

#include <fmt/format.h>

namespace samara::io {

Result<PtyPair> PtyPair::Open() {
  UniqueFd master(::posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC));
  if (!master.valid()) return UnavailableError("posix_openpt: " + ErrnoText(errno));
  if (::grantpt(master.get()) != 0) return UnavailableError("grantpt: " + ErrnoText(errno));
  if (::unlockpt(master.get()) != 0) return UnavailableError("unlockpt: " + ErrnoText(errno));
  char name[128] = {};
  if (::ptsname_r(master.get(), name, sizeof(name)) != 0) {
    return UnavailableError("ptsname_r: " + ErrnoText(errno));
  }
  SAMARA_RETURN_IF_ERROR(SetNonBlocking(master.get(), "pty master"));
  PtyPair pair;
  pair.slave_path_ = name;
  pair.slave_.Reset(::open(name, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC));
  if (!pair.slave_.valid()) return UnavailableError(fmt::format("{}: open: {}", name, ErrnoText(errno)));
  // Raw on both ends: a fresh pty echoes and translates CR/LF, which would
  // corrupt binary protocols before the driver gets to set its own mode.
  SAMARA_RETURN_IF_ERROR(ConfigureRawTty(pair.slave_.get(), SerialOptions{}, name));
  SAMARA_RETURN_IF_ERROR(ConfigureRawTty(master.get(), SerialOptions{}, "pty master"));
  pair.master_ = FdStream(std::move(master), fmt::format("pty master of {}", name));
  return pair;
}

}  // namespace samara::io
