// UNI-T UT372 tachometer behind a WCH CH9325 USB-HID UART bridge: pure
// de-framing and packet parsing (wire facts: docs/devices.md,
// cross-checked against sigrok's src/dmm/ut372.c and serial_hid_ch9325.c).
//
//   HID input report (8 bytes): [0xF0 | n] [n payload bytes] [padding]
//   byte stream → packets of 27 bytes ending "\r\n":
//     [0]       unused by the parser
//     [1..10]   five display digits, least significant first, each a pair of
//               characters encoding one byte as hex, where the device sends
//               0x3A..0x3F for A..F (the "+7" rule of the spec)
//     [11..20]  time display (not decoded; must be valid pairs)
//     [21..22]  flags 1: bit 1 battery, 2 hold, 4 LED
//     [23..24]  flags 2: bit 0 RPM, 1 COUNT, 4 MAX, 5 MIN, 6 AVE
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "lib/common/status.h"

namespace samara::tachometer {

inline constexpr size_t kUt372PacketBytes = 27;
inline constexpr size_t kCh9325ReportBytes = 8;
inline constexpr size_t kCh9325MaxPayload = 7;
inline constexpr int kUt372Baud = 2400;

/// 7-segment codes of 0..9 (index = digit); bit 7 is the decimal point.
inline constexpr std::array<uint8_t, 10> kUt372Segments = {0x7B, 0x60, 0x5E, 0x7C, 0x65,
                                                           0x3D, 0x3F, 0x70, 0x7F, 0x7D};
inline constexpr uint8_t kUt372DecimalPoint = 0x80;
inline constexpr uint8_t kUt372BlankDigit = 0x00;  // leading blank
/// The glyph "L" in the same segment coding (segments d, e and f: the bits
/// that 0 = 0x7B has and 1 = 0x60, 7 = 0x70, 3 = 0x7C tell apart): with a
/// "0" glyph before it, the meter's "0L" overload display.
inline constexpr uint8_t kUt372GlyphL = 0x0B;

/// Why a packet or report was rejected; counted per reason by the driver.
enum class Ut372Error {
  kNone = 0,
  kBadReport,     // HID report with a bad length byte
  kBadLength,     // a line that is not 27 bytes ending CR LF
  kBadPair,       // a character outside the 0x30..0x3F hex alphabet
  kBadDigit,      // a segment pattern that is no digit (setup screens, "----")
  kNotMeasuring,  // neither RPM nor COUNT: the meter is in its setup menu
  kCountMode,     // COUNT mode shows revolutions, not a speed
  kHeldValue,     // HOLD/MAX/MIN/AVE shows a stored value, not the live speed
  kOverflow,      // the display saturated (≥ the configured overflow) or shows "0L"
  kCount_,
};
inline constexpr int kUt372ErrorCount = static_cast<int>(Ut372Error::kCount_);
const char* Ut372ErrorName(Ut372Error error);

/// Feature report (report number 0 first, as HIDIOCSFEATURE wants it) that
/// sets the CH9325's UART: baud little-endian, two zero bytes, data bits − 5.
std::array<uint8_t, 6> Ch9325SetBaudReport(uint16_t baud, int data_bits = 8);

/// Payload bytes of one HID input report; kInvalidArgument when the first
/// byte is not 0xF0 | n with n ≤ 7 and n < report size.
Result<std::span<const uint8_t>> Ch9325Payload(std::span<const uint8_t> report);

/// Splits a byte stream into candidate packets at LF. Bytes seen before the
/// first LF after construction or Reset() are the tail of a packet whose
/// start was missed and are skipped without counting (`skipped_bytes()`);
/// a run longer than `max_line` bytes without LF is returned as a bad line.
class LineFramer {
 public:
  explicit LineFramer(size_t max_line = 2 * kUt372PacketBytes, bool sync_first = true)
      : max_line_(max_line), sync_first_(sync_first), synced_(!sync_first) {}
  /// Appends complete lines (LF included) of `bytes` to `lines`.
  void Push(std::span<const uint8_t> bytes, std::vector<std::string>* lines);
  void Reset() { pending_.clear(); synced_ = !sync_first_; }
  uint64_t skipped_bytes() const { return skipped_bytes_; }
  size_t pending_bytes() const { return pending_.size(); }

 private:
  size_t max_line_;
  bool sync_first_;
  bool synced_;
  std::string pending_;
  uint64_t skipped_bytes_ = 0;
};

struct Ut372Flags {
  bool battery = false, hold = false, led = false;
  bool rpm = false, count = false, max = false, min = false, ave = false;
};

/// A decoded display.
struct Ut372Reading {
  double value = 0.0;     // rpm in RPM mode, revolutions in COUNT mode
  int decimals = 0;       // digits after the decimal point
  Ut372Flags flags;
};

/// Decodes one packet (exactly 27 bytes ending CR LF). Reports kBadLength,
/// kBadPair, kBadDigit or kNotMeasuring, and kOverflow (kOutOfRange) for
/// the "0L" overload display, which is no bad digit; it does not apply
/// driver policy (count mode, held values, the overflow_rpm threshold) —
/// see Ut372SpeedRpm.
Result<Ut372Reading> ParseUt372Packet(std::span<const uint8_t> packet,
                                      Ut372Error* error = nullptr);

struct Ut372Policy {
  bool accept_held = false;      // accept HOLD / MAX / MIN / AVE displays
  double overflow_rpm = 99999.0; // the five-digit display saturates here
};

/// The rotor speed a reading stands for, or the reason it is not one.
Result<double> Ut372SpeedRpm(const Ut372Reading& reading, const Ut372Policy& policy,
                             Ut372Error* error = nullptr);

/// The packet of the "0L" overload display (for emulators and tests).
std::array<uint8_t, kUt372PacketBytes> EncodeUt372OverloadPacket(uint8_t flags2 = 0x01);
/// Builds the packet the meter sends for `rpm` shown with `decimals` digits
/// after the point (for emulators and tests). `flags2` defaults to RPM.
std::array<uint8_t, kUt372PacketBytes> EncodeUt372Packet(double rpm, int decimals = 0,
                                                         uint8_t flags1 = 0,
                                                         uint8_t flags2 = 0x01);
/// Encodes one byte as the meter's two characters.
std::array<uint8_t, 2> EncodeUt372Pair(uint8_t value);
/// Splits a byte stream into CH9325 input reports of at most `per_report`
/// payload bytes (the real bridge mostly sends one byte per report).
std::vector<std::array<uint8_t, kCh9325ReportBytes>> Ch9325Reports(std::span<const uint8_t> bytes,
                                                                   size_t per_report = 1);

inline double RpmToRadPerS(double rpm) { return rpm * (2.0 * 3.14159265358979323846 / 60.0); }

}  // namespace samara::tachometer
