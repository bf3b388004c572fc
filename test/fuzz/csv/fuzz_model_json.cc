// libFuzzer harness for the JSON files the CLI reads back: motor.json
// (`sysid prop --motor`) and prop.json (`model prop --prop`). Any bytes
// must give the values or a Status naming the file, never a crash; values
// that load must satisfy the loaders' checks.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string_view>

#include "apps/samara/json_output.h"
#include "apps/samara/sysid_inputs.h"
#include "test/fuzz/fuzz_check.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto object = samara::cli::ParseJsonObject(text, "fuzz.json");
  if (!object.ok()) {
    FUZZ_CHECK(object.status().message().rfind("fuzz.json: ", 0) == 0);
    return 0;
  }
  FUZZ_CHECK(object->is_object());
  auto motor = samara::cli::MotorFromJson(*object, "fuzz.json");
  if (motor.ok()) {
    FUZZ_CHECK(std::isfinite(motor->k_m_V_s_per_rad) && motor->k_m_V_s_per_rad > 0.0);
    FUZZ_CHECK(std::isfinite(motor->R_m_ohm) && motor->R_m_ohm > 0.0);
  } else {
    FUZZ_CHECK(motor.status().message().rfind("fuzz.json: ", 0) == 0);
  }
  auto prop = samara::cli::PropellerModelFromJson(*object, "fuzz.json");
  if (prop.ok()) {
    FUZZ_CHECK(prop->spec.radius_m > 0.0 && std::isfinite(prop->spec.radius_m));
    FUZZ_CHECK(prop->coefficients.kappa_p >= 0.0 && std::isfinite(prop->coefficients.c1));
  } else {
    FUZZ_CHECK(prop.status().message().rfind("fuzz.json: ", 0) == 0);
  }
  return 0;
}
