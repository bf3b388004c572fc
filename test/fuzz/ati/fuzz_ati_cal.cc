// The strict XML reader and the .cal parser on arbitrary text.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "drivers/ati/common/xml.h"
#include "drivers/ati/daq/calibration.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto xml = samara::drivers::ati::ParseXml(text, "fuzz.xml");
  auto cal = samara::drivers::ati::ParseCalibration(text, "fuzz.cal");
  if (cal.ok()) {
    if (!xml.ok()) __builtin_trap();  // a valid .cal is valid XML
    if (!cal->matrix.allFinite()) __builtin_trap();
  }
  return 0;
}
