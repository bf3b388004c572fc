// Decoding received bytes with lcm-gen's C++ types, safely. lcm-gen's
// decode() (LCM 1.3) trusts the lengths in the bytes it reads:
//  - a string whose length field is 0 or negative: std::string::assign(p,
//    length - 1) throws std::length_error; INT32_MIN is undefined behaviour
//    (length - 1 overflows) and, as it wraps, a 2 GiB read past the buffer;
//  - a variable array with a negative count: resize() throws
//    std::length_error.
// One corrupt or hostile message on the bus would end the process that
// reads it (an exception there crosses LCM's C callback). So every decode
// of received bytes goes through DecodeLcm: a type with strings is first
// checked against its schema by the generic decoder (lcm_schema.h, which
// refuses those lengths), and any exception is a refusal. Types without
// strings (the high-rate sensor streams) skip the schema check.
// Found by test/fuzz/logio/fuzz_logio_schema.cc, which also checks that
// kHasStrings is right for every samara type.
#pragma once

#include <climits>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>

#include "lib/logio/lcm_schema.h"
#include "samara/device_status_t.hpp"
#include "samara/log_info_t.hpp"
#include "samara/logger_status_t.hpp"
#include "samara/run_marker_t.hpp"
#include "samara/session_info_t.hpp"

namespace samara::logio {

/// True for the samara types with a string member.
template <typename Msg>
inline constexpr bool kHasStrings = false;
template <>
inline constexpr bool kHasStrings<samara::device_status_t> = true;
template <>
inline constexpr bool kHasStrings<samara::log_info_t> = true;
template <>
inline constexpr bool kHasStrings<samara::logger_status_t> = true;
template <>
inline constexpr bool kHasStrings<samara::run_marker_t> = true;
template <>
inline constexpr bool kHasStrings<samara::session_info_t> = true;

/// The number of bytes decode() consumed, or -1 when the bytes are not a
/// `Msg` (including every input lcm-gen's code would throw or misbehave on).
template <typename Msg>
int DecodeLcm(Msg& msg, const void* data, size_t size) noexcept {
  if (size > static_cast<size_t>(INT_MAX)) return -1;
  try {
    if constexpr (kHasStrings<Msg>) {
      const LcmTypeRegistry& types = SamaraTypes();
      const LcmStruct* type = types.Find(std::string("samara.") + Msg::getTypeName());
      if (type == nullptr ||
          !DecodeMessage(types, *type, static_cast<const uint8_t*>(data), size).ok()) {
        return -1;
      }
    }
    return msg.decode(data, 0, static_cast<int>(size));
  } catch (const std::exception&) {
    return -1;
  }
}

}  // namespace samara::logio
