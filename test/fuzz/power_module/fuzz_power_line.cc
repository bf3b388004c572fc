// libFuzzer harness for the power-module line protocol: arbitrary bytes,
// split into lines as the driver does, through parsing, formatting,
// scaling, sequence tracking and clock mapping.
#include <cmath>
#include <cstdint>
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
    // What the parser accepts, the formatter writes back as a line the
    // parser accepts again with the same sequence, time and codes.
    Result<PowerLine> again = ParsePowerLine(FormatPowerLine(*parsed, 6));
    FUZZ_CHECK(again.ok());
    FUZZ_CHECK(again->sequence == parsed->sequence);
    FUZZ_CHECK(again->module_time_us == parsed->module_time_us);
    FUZZ_CHECK(again->kind == parsed->kind);
    if (parsed->kind == PowerLine::Kind::kRaw) {
      FUZZ_CHECK(again->voltage_code == parsed->voltage_code);
    }
    Result<PowerReading> reading = ToReading(*parsed, adc, 0.0, limits);
    if (reading.ok()) {
      FUZZ_CHECK(std::isfinite(reading->voltage_V) && std::isfinite(reading->current_A));
      FUZZ_CHECK(reading->voltage_V >= limits.min_voltage_V &&
                 reading->voltage_V <= limits.max_voltage_V);
    }
    (void)sequence.Observe(parsed->sequence);
    receive += 33'333 + (parsed->module_time_us % 5000);
    const int64_t mapped = clock.Map(parsed->module_time_us, receive);
    FUZZ_CHECK(mapped <= receive);
    (void)mapped;
  }
  return 0;
}
