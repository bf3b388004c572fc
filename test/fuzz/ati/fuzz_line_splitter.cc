// The serial line reader on arbitrary bytes fed in arbitrary chunks.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "drivers/io/serial/line_splitter.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  samara::io::LineSplitter lines(1 + data[0] % 64);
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
      total_out += (*l)->size();
    }
  }
  if (total_out > size) __builtin_trap();
  return 0;
}
