#include "drivers/io/serial/line_splitter.h"

#include <fmt/format.h>

namespace samara::io {

Result<std::optional<std::string>> LineSplitter::Next() {
  for (;;) {
    if (after_cr_ && !buffer_.empty()) {
      if (buffer_[0] == '\n') buffer_.erase(0, 1);
      after_cr_ = false;
    }
    const size_t end = buffer_.find_first_of("\r\n");
    if (end == std::string::npos) {
      if (buffer_.size() > max_line_bytes_) {
        buffer_.clear();
        discarding_ = true;
        return OutOfRangeError(fmt::format("line longer than {} bytes", max_line_bytes_));
      }
      return std::optional<std::string>();
    }
    std::string line = buffer_.substr(0, end);
    after_cr_ = buffer_[end] == '\r';
    buffer_.erase(0, end + 1);
    if (discarding_) {
      // The tail of a line already reported as too long.
      discarding_ = false;
      continue;
    }
    if (line.size() > max_line_bytes_) {
      return OutOfRangeError(fmt::format("line longer than {} bytes", max_line_bytes_));
    }
    return std::optional<std::string>(std::move(line));
  }
}

std::string LineSplitter::TakeBuffered() {
  if (after_cr_ && !buffer_.empty() && buffer_[0] == '\n') buffer_.erase(0, 1);
  if (!buffer_.empty()) after_cr_ = false;
  std::string out;
  out.swap(buffer_);
  discarding_ = false;
  return out;
}

void LineSplitter::Clear() {
  buffer_.clear();
  after_cr_ = false;
  discarding_ = false;
}

}  // namespace samara::io
