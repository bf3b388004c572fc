// The .lcm parser and the generic decoder on arbitrary input. First byte
// even: the rest is a message body decoded as each samara type (the right
// fingerprint is prepended so decoding goes past it), by the generic decoder
// and by lcm-gen's code (through logio::DecodeLcm): both accept the same bodies,
// and what lcm-gen decoded, re-encoded, decodes generically to the same
// values. Odd: the rest is "SCHEMA\n%%\nBODY": the schema is parsed, and the
// body decoded as each of its types.
#include <cstring>
#include <string>
#include <vector>

#include "lib/logio/lcm_decode.h"
#include "lib/logio/lcm_schema.h"
#include "samara/device_status_t.hpp"
#include "samara/force_torque_t.hpp"
#include "samara/log_info_t.hpp"
#include "samara/logger_status_t.hpp"
#include "samara/power_t.hpp"
#include "samara/run_marker_t.hpp"
#include "samara/session_info_t.hpp"
#include "samara/supply_command_t.hpp"
#include "samara/supply_state_t.hpp"
#include "samara/tachometer_t.hpp"
#include "samara/turntable_command_t.hpp"
#include "samara/turntable_state_t.hpp"
#include "test/fuzz/fuzz_check.h"

namespace {

bool SameValues(const samara::logio::LcmValue& a, const samara::logio::LcmValue& b) {
  if (a.kind != b.kind || a.text != b.text || a.children.size() != b.children.size()) return false;
  for (size_t i = 0; i < a.children.size(); ++i) {
    if (!SameValues(a.children[i], b.children[i])) return false;
  }
  return true;
}

// lcm-gen's decoder against the generic one on the same message.
template <typename Msg>
void CrossCheck(const samara::logio::LcmTypeRegistry& types, const std::vector<uint8_t>& msg,
                const samara::Result<samara::logio::LcmValue>& generic) {
  FUZZ_CHECK(types.Fingerprint(std::string("samara.") + Msg::getTypeName()) ==
             static_cast<uint64_t>(Msg::getHash()));
  // DecodeLcm checks the schema first exactly for the types with strings.
  const auto* type = types.Find(std::string("samara.") + Msg::getTypeName());
  bool strings = false;
  for (const auto& member : type->members)
    strings |= member.primitive == samara::logio::Primitive::kString;
  FUZZ_CHECK(strings == samara::logio::kHasStrings<Msg>);
  Msg m;
  const int used = samara::logio::DecodeLcm(m, msg.data(), msg.size());
  FUZZ_CHECK((used >= 0) == generic.ok());
  if (used < 0) return;
  // A decoded string may hold a NUL; lcm-gen's encode writes it as a C
  // string (up to the NUL), so the message can come out shorter than
  // getEncodedSize(), and decodes to what the generic decoder read (which
  // stops at the NUL too).
  std::vector<uint8_t> again(static_cast<size_t>(m.getEncodedSize()));
  const int written = m.encode(again.data(), 0, static_cast<int>(again.size()));
  FUZZ_CHECK(written >= 8 && written <= static_cast<int>(again.size()));
  auto back =
      samara::logio::DecodeMessage(types, *type, again.data(), static_cast<size_t>(written));
  FUZZ_CHECK(back.ok() && SameValues(*back, *generic));
}

void DecodeAll(const samara::logio::LcmTypeRegistry& types, const uint8_t* body, size_t size,
               bool samara_types) {
  std::vector<uint8_t> msg(8 + size);
  if (size > 0) std::memcpy(msg.data() + 8, body, size);
  for (const std::string& name : types.TypeNames()) {
    uint64_t fp = types.Fingerprint(name);
    for (int i = 0; i < 8; ++i)
      msg[static_cast<size_t>(i)] = static_cast<uint8_t>(fp >> (56 - 8 * i));
    auto generic = samara::logio::DecodeMessage(types, *types.Find(name), msg.data(), msg.size());
    if (!samara_types) continue;
    if (name == "samara.device_status_t")
      CrossCheck<samara::device_status_t>(types, msg, generic);
    else if (name == "samara.force_torque_t")
      CrossCheck<samara::force_torque_t>(types, msg, generic);
    else if (name == "samara.log_info_t")
      CrossCheck<samara::log_info_t>(types, msg, generic);
    else if (name == "samara.logger_status_t")
      CrossCheck<samara::logger_status_t>(types, msg, generic);
    else if (name == "samara.power_t")
      CrossCheck<samara::power_t>(types, msg, generic);
    else if (name == "samara.run_marker_t")
      CrossCheck<samara::run_marker_t>(types, msg, generic);
    else if (name == "samara.session_info_t")
      CrossCheck<samara::session_info_t>(types, msg, generic);
    else if (name == "samara.supply_command_t")
      CrossCheck<samara::supply_command_t>(types, msg, generic);
    else if (name == "samara.supply_state_t")
      CrossCheck<samara::supply_state_t>(types, msg, generic);
    else if (name == "samara.tachometer_t")
      CrossCheck<samara::tachometer_t>(types, msg, generic);
    else if (name == "samara.turntable_command_t")
      CrossCheck<samara::turntable_command_t>(types, msg, generic);
    else if (name == "samara.turntable_state_t")
      CrossCheck<samara::turntable_state_t>(types, msg, generic);
    else
      FUZZ_CHECK(!"a samara type without a cross-check");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  if ((data[0] & 1) == 0) {
    DecodeAll(samara::logio::SamaraTypes(), data + 1, size - 1, true);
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
  DecodeAll(types, reinterpret_cast<const uint8_t*>(body.data()), body.size(), false);
  return 0;
}
