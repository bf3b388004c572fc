// libFuzzer harness for the power-module line protocol: arbitrary bytes,
// split into lines as the driver does, through parsing, formatting,
// scaling, sequence tracking and clock mapping.
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>

#include "drivers/power_module/protocol.h"
#include "test/fuzz/fuzz_check.h"

using namespace samara::power_module;
using samara::Result;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string_view input(reinterpret_cast<const char*>(data), size);
  SequenceTracker sequence(100, 8);
  ModuleClock clock(200.0);
  AdcScaling adc;
  ReadingLimits limits;
  int64_t receive = 1'700'000'000'000'000;
  while (!input.empty()) {
    const size_t nl = input.find('\n');
    const std::string_view line = input.substr(0, nl);
    input.remove_prefix(nl == std::string_view::npos ? input.size() : nl + 1);
    LineError reason = LineError::kNone;
    std::optional<uint32_t> seq;
    Result<PowerLine> parsed = ParsePowerLine(line, &reason, &seq);
    if (!parsed.ok()) {
      FUZZ_CHECK(reason != LineError::kNone);
      continue;
    }
    FUZZ_CHECK(seq && *seq == parsed->sequence);
    FUZZ_CHECK(line.size() <= kMaxLineBytes + 1);
    if (parsed->kind == PowerLine::Kind::kEngineering) {
      // Finite, and no more digits than a reading has (PROTOCOL.md).
      FUZZ_CHECK(std::isfinite(parsed->voltage_V) && std::isfinite(parsed->current_A));
      FUZZ_CHECK(std::abs(parsed->voltage_V) < 1e6 && std::abs(parsed->current_A) < 1e6);
    }
    // What the parser accepts, the formatter writes back (at its widest
    // precision, which is exact for the digits the parser accepts) as a line
    // within the length limit that the parser accepts again with the same
    // sequence, time, values and codes.
    const std::string formatted = FormatPowerLine(*parsed, 6);
    FUZZ_CHECK(formatted.size() <= kMaxLineBytes);
    Result<PowerLine> again = ParsePowerLine(formatted);
    FUZZ_CHECK(again.ok());
    FUZZ_CHECK(again->sequence == parsed->sequence);
    FUZZ_CHECK(again->module_time_us == parsed->module_time_us);
    FUZZ_CHECK(again->kind == parsed->kind);
    if (parsed->kind == PowerLine::Kind::kRaw) {
      FUZZ_CHECK(again->voltage_code == parsed->voltage_code);
      FUZZ_CHECK(again->current_code == parsed->current_code);
    } else {
      FUZZ_CHECK(again->voltage_V == parsed->voltage_V);
      FUZZ_CHECK(again->current_A == parsed->current_A);
      // The formatter's shorter precisions still make lines the parser takes.
      FUZZ_CHECK(ParsePowerLine(FormatPowerLine(*parsed, 4)).ok() ||
                 std::abs(parsed->voltage_V) >= 999999.99995 ||
                 std::abs(parsed->current_A) >= 999999.99995);
    }
    Result<PowerReading> reading = ToReading(*parsed, adc, 0.0, limits);
    if (reading.ok()) {
      FUZZ_CHECK(std::isfinite(reading->voltage_V) && std::isfinite(reading->current_A));
      FUZZ_CHECK(reading->voltage_V >= limits.min_voltage_V &&
                 reading->voltage_V <= limits.max_voltage_V);
      FUZZ_CHECK(std::abs(reading->current_A) <= limits.max_abs_current_A);
    }
    (void)sequence.Observe(parsed->sequence);
    receive += 33'333 + (parsed->module_time_us % 5000);
    const int64_t mapped = clock.Map(parsed->module_time_us, receive);
    FUZZ_CHECK(mapped <= receive);
    (void)mapped;
  }
  return 0;
}
