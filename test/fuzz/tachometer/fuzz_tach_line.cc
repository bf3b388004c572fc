// libFuzzer harness for the generic tachometer line parser.
#include <cmath>
#include <cstdint>
#include <string_view>

#include "drivers/tachometer/line_protocol.h"
#include "test/fuzz/fuzz_check.h"

using namespace samara::tachometer;
using samara::Result;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view line(reinterpret_cast<const char*>(data), size);
  for (SpeedUnit unit : {SpeedUnit::kRpm, SpeedUnit::kRadPerS, SpeedUnit::kHz}) {
    Result<double> omega = ParseSpeedLine(line, unit, 20000.0);
    if (omega.ok()) {
      FUZZ_CHECK(std::isfinite(*omega));
      FUZZ_CHECK(*omega >= 0.0 && *omega <= 20000.0);
    }
  }
  (void)ParseSpeedUnit(line);
  return 0;
}
