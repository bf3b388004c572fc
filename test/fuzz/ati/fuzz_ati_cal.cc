// The strict XML reader and the .cal parser on arbitrary text: a valid .cal
// is valid XML, and what the parser accepts keeps every promise of
// cal_invariants.h (finite SI values, finite forces for any ±10 V reading).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "drivers/ati/common/xml.h"
#include "drivers/ati/daq/calibration.h"
#include "test/fuzz/ati/cal_invariants.h"
#include "test/fuzz/fuzz_check.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto xml = samara::drivers::ati::ParseXml(text, "fuzz.xml");
  if (!xml.ok()) FUZZ_CHECK(xml.status().message().rfind("fuzz.xml:", 0) == 0);
  auto cal = samara::drivers::ati::ParseCalibration(text, "fuzz.cal");
  if (!cal.ok()) {
    FUZZ_CHECK(cal.status().message().rfind("fuzz.cal:", 0) == 0);
    return 0;
  }
  FUZZ_CHECK(xml.ok());
  samara::fuzz::CheckCalibration(*cal);
  return 0;
}
