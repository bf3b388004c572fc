// Where the runtime's messages go besides LCM: an in-process consumer (the
// run's event log, a dashboard) gets every message the runtime publishes,
// already encoded, with no network hop in between.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

namespace samara::runtime {

class MessageSink {
 public:
  virtual ~MessageSink() = default;
  // One message, LCM-encoded, stamped with the runtime clock's utime (host
  // epoch µs, or the simulated clock of a sim rig). Called on the control
  // loop's thread; the bytes are valid only during the call. A sink that
  // would block the loop of a real rig must not (see LogRecorder).
  virtual void Write(const std::string& channel, int64_t utime, const uint8_t* data,
                     size_t size) = 0;
  // Why the sink can no longer do its job (the run's log could not be
  // written), or nothing. A runtime feeding a sink that failed ends its run
  // as a fault at the next tick. Cheap: called once per message.
  virtual std::optional<std::string> failure() const { return std::nullopt; }
};

}  // namespace samara::runtime
