// Splits a byte stream into lines ended by LF, CR or CR LF, as serial
// instruments send them (the GPD-3303S ends with CR LF or LF depending on
// firmware, the UT372 with CR). Pure: feed bytes, take lines.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include "lib/common/status.h"

namespace samara::io {

class LineSplitter {
 public:
  /// Lines longer than `max_line_bytes` (without terminator) are an error.
  explicit LineSplitter(size_t max_line_bytes = 4096) : max_line_bytes_(max_line_bytes) {}

  void Feed(std::string_view bytes) { buffer_.append(bytes); }
  /// The next complete line without its terminator, or nullopt if none is
  /// complete yet. kOutOfRange when the buffered line exceeds the limit (the
  /// over-long bytes are discarded up to the next terminator, so the
  /// stream resynchronizes).
  Result<std::optional<std::string>> Next();
  /// Forgets buffered bytes (after a flush of the port).
  void Clear();
  /// Returns and forgets the bytes of the incomplete line (for a caller
  /// switching from lines to raw reads).
  std::string TakeBuffered();
  size_t buffered() const { return buffer_.size(); }

 private:
  size_t max_line_bytes_;
  std::string buffer_;
  // A CR ended the previous line: an LF right after it belongs to it.
  bool after_cr_ = false;
  bool discarding_ = false;
};

}  // namespace samara::io
