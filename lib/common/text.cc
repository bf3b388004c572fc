#include "lib/common/text.h"

#include <fmt/format.h>

namespace samara {

std::string QuoteForMessage(std::string_view bytes, std::size_t max_shown) {
  std::string out = "'";
  for (std::size_t i = 0; i < bytes.size() && i < max_shown; ++i) {
    const auto c = static_cast<unsigned char>(bytes[i]);
    if (c >= 0x20 && c < 0x7f && c != '\'') {
      out += static_cast<char>(c);
    } else {
      out += fmt::format("\\x{:02x}", c);
    }
  }
  if (bytes.size() > max_shown) out += "...";
  return out + "'";
}

std::string Counted(unsigned long long n, std::string_view singular, std::string_view plural) {
  if (n == 1) return fmt::format("1 {}", singular);
  if (plural.empty()) return fmt::format("{} {}s", n, singular);
  return fmt::format("{} {}", n, plural);
}

}  // namespace samara
