#include "drivers/tachometer/ut372_protocol.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace samara::tachometer {
namespace {

Status Fail(Ut372Error reason, Ut372Error* out, std::string message) {
  if (out != nullptr) *out = reason;
  if (reason == Ut372Error::kOverflow) return OutOfRangeError(std::move(message));
  return InvalidArgumentError(std::move(message));
}

// The meter sends 0x30..0x3F; the spec's "+7 above 0x39" turns 0x3A..0x3F
// into 'A'..'F', i.e. the nibble is simply c − 0x30.
int Nibble(uint8_t c) { return (c >= 0x30 && c <= 0x3F) ? c - 0x30 : -1; }

int DecodePair(std::span<const uint8_t> packet, size_t at) {
  const int hi = Nibble(packet[at]);
  const int lo = Nibble(packet[at + 1]);
  return (hi < 0 || lo < 0) ? -1 : hi * 16 + lo;
}

}  // namespace

const char* Ut372ErrorName(Ut372Error error) {
  switch (error) {
    case Ut372Error::kNone: return "none";
    case Ut372Error::kBadReport: return "bad_report";
    case Ut372Error::kBadLength: return "bad_length";
    case Ut372Error::kBadPair: return "bad_pair";
    case Ut372Error::kBadDigit: return "bad_digit";
    case Ut372Error::kNotMeasuring: return "not_measuring";
    case Ut372Error::kCountMode: return "count_mode";
    case Ut372Error::kHeldValue: return "held_value";
    case Ut372Error::kOverflow: return "overflow";
    case Ut372Error::kCount_: break;
  }
  return "unknown";
}

std::array<uint8_t, 6> Ch9325SetBaudReport(uint16_t baud, int data_bits) {
  return {0x00,
          static_cast<uint8_t>(baud & 0xFF),
          static_cast<uint8_t>(baud >> 8),
          0x00,
          0x00,
          static_cast<uint8_t>(data_bits - 5)};
}

Result<std::span<const uint8_t>> Ch9325Payload(std::span<const uint8_t> report) {
  if (report.empty()) return InvalidArgumentError("empty HID report");
  const uint8_t head = report[0];
  if ((head & 0xF0) != 0xF0) {
    return InvalidArgumentError(fmt::format("HID report byte 0 is {:#04x}, expected 0xF0|n", head));
  }
  const size_t n = head & 0x0F;
  if (n > kCh9325MaxPayload || n + 1 > report.size()) {
    return InvalidArgumentError(
        fmt::format("HID report claims {} payload bytes in a {}-byte report", n, report.size()));
  }
  return report.subspan(1, n);
}

void LineFramer::Push(std::span<const uint8_t> bytes, std::vector<std::string>* lines) {
  for (uint8_t b : bytes) {
    if (!synced_) {
      ++skipped_bytes_;
      if (b == '\n') synced_ = true;
      continue;
    }
    pending_.push_back(static_cast<char>(b));
    if (b == '\n') {
      lines->push_back(std::move(pending_));
      pending_.clear();
    } else if (pending_.size() > max_line_) {
      // Hand the garbage over so it is counted, and keep looking for a LF.
      lines->push_back(std::move(pending_));
      pending_.clear();
    }
  }
}

Result<Ut372Reading> ParseUt372Packet(std::span<const uint8_t> packet, Ut372Error* error) {
  if (error != nullptr) *error = Ut372Error::kNone;
  if (packet.size() != kUt372PacketBytes || packet[25] != '\r' || packet[26] != '\n') {
    return Fail(Ut372Error::kBadLength, error,
                fmt::format("packet of {} bytes, expected {} ending CR LF", packet.size(),
                            kUt372PacketBytes));
  }
  std::array<int, 12> pairs{};
  for (size_t i = 0; i < pairs.size(); ++i) {
    pairs[i] = DecodePair(packet, 1 + 2 * i);
    if (pairs[i] < 0) {
      const size_t at = Nibble(packet[1 + 2 * i]) < 0 ? 1 + 2 * i : 2 + 2 * i;
      return Fail(Ut372Error::kBadPair, error,
                  fmt::format("byte {}: {:#04x} is not a hex character of the meter", at,
                              packet[at]));
    }
  }
  Ut372Reading out;
  const int flags1 = pairs[10];
  const int flags2 = pairs[11];
  out.flags.battery = flags1 & (1 << 1);
  out.flags.hold = flags1 & (1 << 2);
  out.flags.led = flags1 & (1 << 4);
  out.flags.rpm = flags2 & (1 << 0);
  out.flags.count = flags2 & (1 << 1);
  out.flags.max = flags2 & (1 << 4);
  out.flags.min = flags2 & (1 << 5);
  out.flags.ave = flags2 & (1 << 6);
  if (!out.flags.rpm && !out.flags.count) {
    return Fail(Ut372Error::kNotMeasuring, error,
                fmt::format("bytes 23-24: flags {:#04x} set neither RPM nor COUNT (setup menu)",
                            flags2));
  }

  // The overload display: an "L" glyph with only "0" glyphs (and blanks)
  // before it, "0L". Not a digit, and not a bad one either.
  {
    bool has_l = false, only_zeros = true;
    for (int i = 0; i < 5; ++i) {
      const uint8_t segments = static_cast<uint8_t>(pairs[i]) & ~kUt372DecimalPoint;
      if (segments == kUt372GlyphL) {
        has_l = true;
      } else if (segments != kUt372Segments[0] && segments != kUt372BlankDigit) {
        only_zeros = false;
      }
    }
    if (has_l && only_zeros) {
      return Fail(Ut372Error::kOverflow, error, "bytes 1-10: the display shows 0L (overload)");
    }
  }
  // Most significant digit first, so leading blanks can be told from holes.
  int64_t value = 0;
  int decimal_points = 0;
  bool seen_digit = false;
  for (int i = 4; i >= 0; --i) {
    const uint8_t code = static_cast<uint8_t>(pairs[i]);
    const uint8_t segments = code & ~kUt372DecimalPoint;
    const size_t at = 1 + 2 * static_cast<size_t>(i);
    if (segments == kUt372BlankDigit && !(code & kUt372DecimalPoint) && !seen_digit) continue;
    const auto* it = std::find(kUt372Segments.begin(), kUt372Segments.end(), segments);
    if (it == kUt372Segments.end()) {
      return Fail(Ut372Error::kBadDigit, error,
                  fmt::format("bytes {}-{}: segments {:#04x} are no digit", at, at + 1, code));
    }
    seen_digit = true;
    value = value * 10 + (it - kUt372Segments.begin());
    if (code & kUt372DecimalPoint) {
      ++decimal_points;
      out.decimals = i;
    }
  }
  if (!seen_digit) return Fail(Ut372Error::kBadDigit, error, "bytes 1-10: blank display");
  if (decimal_points > 1) {
    return Fail(Ut372Error::kBadDigit, error,
                fmt::format("bytes 1-10: {} decimal points", decimal_points));
  }
  out.value = static_cast<double>(value) / std::pow(10.0, out.decimals);
  return out;
}

Result<double> Ut372SpeedRpm(const Ut372Reading& reading, const Ut372Policy& policy,
                             Ut372Error* error) {
  if (error != nullptr) *error = Ut372Error::kNone;
  if (!reading.flags.rpm) {
    return Fail(Ut372Error::kCountMode, error, "meter is in COUNT mode, not measuring speed");
  }
  const Ut372Flags& f = reading.flags;
  if (!policy.accept_held && (f.hold || f.max || f.min || f.ave)) {
    return Fail(Ut372Error::kHeldValue, error,
                fmt::format("display shows a {} value, not the live speed",
                            f.hold ? "held" : f.max ? "MAX" : f.min ? "MIN" : "AVE"));
  }
  if (reading.value >= policy.overflow_rpm) {
    return Fail(Ut372Error::kOverflow, error,
                fmt::format("{:g} rpm: display saturated (≥ {:g})", reading.value,
                            policy.overflow_rpm));
  }
  return reading.value;
}

std::array<uint8_t, 2> EncodeUt372Pair(uint8_t value) {
  return {static_cast<uint8_t>(0x30 + (value >> 4)), static_cast<uint8_t>(0x30 + (value & 0x0F))};
}

std::array<uint8_t, kUt372PacketBytes> EncodeUt372Packet(double rpm, int decimals, uint8_t flags1,
                                                         uint8_t flags2) {
  decimals = std::clamp(decimals, 0, 4);
  int64_t shown = std::llround(rpm * std::pow(10.0, decimals));
  shown = std::clamp<int64_t>(shown, 0, 99999);
  std::array<uint8_t, kUt372PacketBytes> p{};
  p[0] = '0';
  int64_t rest = shown;
  for (int i = 0; i < 5; ++i) {
    const int digit = static_cast<int>(rest % 10);
    rest /= 10;
    // Digits above both the last non-zero one and the decimal point are blank.
    const bool blank = i > decimals && shown < static_cast<int64_t>(std::pow(10.0, i));
    uint8_t code = blank ? kUt372BlankDigit : kUt372Segments[digit];
    if (decimals > 0 && i == decimals) code |= kUt372DecimalPoint;
    const auto pair = EncodeUt372Pair(code);
    p[1 + 2 * i] = pair[0];
    p[2 + 2 * i] = pair[1];
  }
  for (size_t i = 11; i <= 20; ++i) p[i] = '0';
  const auto f1 = EncodeUt372Pair(flags1);
  const auto f2 = EncodeUt372Pair(flags2);
  p[21] = f1[0];
  p[22] = f1[1];
  p[23] = f2[0];
  p[24] = f2[1];
  p[25] = '\r';
  p[26] = '\n';
  return p;
}

std::array<uint8_t, kUt372PacketBytes> EncodeUt372OverloadPacket(uint8_t flags2) {
  std::array<uint8_t, kUt372PacketBytes> p = EncodeUt372Packet(0.0, 0, 0, flags2);
  // Least significant digit first: "L" in digit 0, "0" in digit 1, blanks.
  const uint8_t digits[5] = {kUt372GlyphL, kUt372Segments[0], kUt372BlankDigit, kUt372BlankDigit,
                             kUt372BlankDigit};
  for (int i = 0; i < 5; ++i) {
    const auto pair = EncodeUt372Pair(digits[i]);
    p[1 + 2 * i] = pair[0];
    p[2 + 2 * i] = pair[1];
  }
  return p;
}

std::vector<std::array<uint8_t, kCh9325ReportBytes>> Ch9325Reports(std::span<const uint8_t> bytes,
                                                                   size_t per_report) {
  per_report = std::clamp<size_t>(per_report, 1, kCh9325MaxPayload);
  std::vector<std::array<uint8_t, kCh9325ReportBytes>> reports;
  for (size_t at = 0; at < bytes.size(); at += per_report) {
    const size_t n = std::min(per_report, bytes.size() - at);
    std::array<uint8_t, kCh9325ReportBytes> r{};
    r[0] = static_cast<uint8_t>(0xF0 | n);
    std::copy_n(bytes.begin() + at, n, r.begin() + 1);
    reports.push_back(r);
  }
  return reports;
}

}  // namespace samara::tachometer
