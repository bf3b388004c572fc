// A pseudo-terminal pair for device emulators: the emulator talks on the
// master side; the driver under test opens slave_path() with SerialPort
// exactly as it would open /dev/ttyUSB0.
#pragma once

#include <string>

#include "drivers/io/serial/serial_port.h"
#include "lib/common/status.h"

namespace samara::io {

class PtyPair {
 public:
  /// posix_openpt + grantpt + unlockpt; both sides in raw mode. The pair
  /// keeps its own slave descriptor open, so the master never sees EIO
  /// while the driver closes and reopens the port.
  static Result<PtyPair> Open();
  PtyPair() = default;
  PtyPair(PtyPair&&) = default;
  PtyPair& operator=(PtyPair&&) = default;

  /// "/dev/pts/N": what the driver opens.
  const std::string& slave_path() const { return slave_path_; }
  /// The emulator's end: Read, ReadLine, WriteAll, FlushInput.
  FdStream& master() { return master_; }
  /// Closes the pair's own slave descriptor: once the driver closes too, the
  /// master reads kUnavailable (EIO), as after an unplug.
  void CloseSlave() { slave_.Reset(); }

 private:
  FdStream master_;
  UniqueFd slave_;
  std::string slave_path_;
};

}  // namespace samara::io
