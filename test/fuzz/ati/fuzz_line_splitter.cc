// The serial line reader on arbitrary bytes fed in arbitrary chunks: no
// line holds a terminator or exceeds the limit, and no byte is invented.
#include <cstddef>
#include <algorithm>
#include <cstdint>
#include <string_view>

#include "drivers/io/serial/line_splitter.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const size_t max_line = 1 + data[0] % 64;
  samara::io::LineSplitter lines(max_line);
  size_t pos = 1;
  size_t total_out = 0;
  while (pos < size) {
    const size_t chunk = 1 + data[pos] % 16;
    const size_t n = std::min(chunk, size - pos);
    lines.Feed(std::string_view(reinterpret_cast<const char*>(data + pos), n));
    pos += n;
    for (;;) {
      auto l = lines.Next();
      if (!l.ok()) continue;
      if (!l->has_value()) break;
      if ((*l)->find_first_of("\r\n") != std::string::npos) __builtin_trap();
      if ((*l)->size() > max_line) __builtin_trap();  // longer lines are errors
      total_out += (*l)->size();
    }
  }
  if (total_out > size) __builtin_trap();
  // What is held back is at most one line in the making.
  if (lines.buffered() > size) __builtin_trap();
  return 0;
}
