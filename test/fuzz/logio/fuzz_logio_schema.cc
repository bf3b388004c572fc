// The .lcm parser and the generic decoder on arbitrary input. First byte
// even: the rest is a message body decoded as each samara type (the right
// fingerprint is prepended so decoding goes past it). Odd: the rest is
// "SCHEMA\n%%\nBODY": the schema is parsed, and the body decoded as each of
// its types.
#include <cstring>
#include <string>
#include <vector>

#include "lib/logio/lcm_schema.h"

namespace {

void DecodeAll(const samara::logio::LcmTypeRegistry& types, const uint8_t* body, size_t size) {
  std::vector<uint8_t> msg(8 + size);
  if (size > 0) std::memcpy(msg.data() + 8, body, size);
  for (const std::string& name : types.TypeNames()) {
    uint64_t fp = types.Fingerprint(name);
    for (int i = 0; i < 8; ++i) msg[static_cast<size_t>(i)] = static_cast<uint8_t>(fp >> (56 - 8 * i));
    (void)samara::logio::DecodeMessage(types, *types.Find(name), msg.data(), msg.size());
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  if ((data[0] & 1) == 0) {
    DecodeAll(samara::logio::SamaraTypes(), data + 1, size - 1);
    return 0;
  }
  std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  std::string body;
  if (size_t sep = text.find("\n%%\n"); sep != std::string::npos) {
    body = text.substr(sep + 4);
    text.resize(sep);
  }
  auto parsed = samara::logio::ParseLcmSource(text, "fuzz.lcm");
  if (!parsed.ok()) return 0;
  samara::logio::LcmTypeRegistry types;
  if (!types.Add(*parsed).ok()) return 0;
  DecodeAll(types, reinterpret_cast<const uint8_t*>(body.data()), body.size());
  return 0;
}
