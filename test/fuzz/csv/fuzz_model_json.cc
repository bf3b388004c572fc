// libFuzzer harness for the JSON files the CLI reads back: motor.json
// (`sysid prop --motor`) and prop.json (`model prop --prop`). Any bytes
// must give the values or a Status naming the file, never a crash; values
// that load must satisfy the loaders' checks and plausible ranges
// (lib/inputs): nothing like 1e308 gets through.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string_view>

#include "lib/inputs/json_file.h"
#include "lib/inputs/model_files.h"
#include "lib/inputs/ranges.h"
#include "test/fuzz/fuzz_check.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto object = samara::inputs::ParseJsonObject(text, "fuzz.json");
  if (!object.ok()) {
    FUZZ_CHECK(object.status().message().rfind("fuzz.json: ", 0) == 0);
    return 0;
  }
  FUZZ_CHECK(object->is_object());
  auto motor = samara::inputs::MotorFromJson(*object, "fuzz.json");
  namespace ranges = samara::inputs::ranges;
  if (motor.ok()) {
    FUZZ_CHECK(std::isfinite(motor->k_m_V_s_per_rad) && motor->k_m_V_s_per_rad > 0.0);
    FUZZ_CHECK(std::isfinite(motor->R_m_ohm) && motor->R_m_ohm > 0.0);
    FUZZ_CHECK(motor->k_m_V_s_per_rad <= ranges::kMotorConstant.max);
    FUZZ_CHECK(motor->R_m_ohm <= ranges::kResistance.max);
  } else {
    FUZZ_CHECK(motor.status().message().rfind("fuzz.json: ", 0) == 0);
  }
  auto prop = samara::inputs::PropellerModelFromJson(*object, "fuzz.json");
  if (prop.ok()) {
    FUZZ_CHECK(prop->spec.radius_m > 0.0 && std::isfinite(prop->spec.radius_m));
    FUZZ_CHECK(prop->coefficients.kappa_p >= 0.0 && std::isfinite(prop->coefficients.c1));
    FUZZ_CHECK(prop->spec.radius_m <= ranges::kRadius.max);
    FUZZ_CHECK(prop->spec.rho_kg_per_m3 <= ranges::kAirDensity.max);
    FUZZ_CHECK(prop->coefficients.c1 <= ranges::kC1.max && prop->coefficients.c2 <= ranges::kC2.max);
    FUZZ_CHECK(prop->coefficients.c3 <= ranges::kC3.max && prop->coefficients.kappa_p <= ranges::kKappa.max);
    for (const auto& r : prop->data_range) FUZZ_CHECK(std::isfinite(r.min) && r.min <= r.max);
  } else {
    FUZZ_CHECK(prop.status().message().rfind("fuzz.json: ", 0) == 0);
  }
  auto lift_drag = samara::inputs::LiftDragModelFromJson(*object, "fuzz.json");
  if (lift_drag.ok()) {
    for (double v : {lift_drag->coefficients.C_L0, lift_drag->coefficients.C_L1,
                     lift_drag->coefficients.C_D0, lift_drag->coefficients.C_D1}) {
      FUZZ_CHECK(std::isfinite(v) && std::abs(v) <= ranges::kLiftDrag.max);
    }
    FUZZ_CHECK(lift_drag->rho > 0.0 && lift_drag->rho <= ranges::kAirDensity.max);
  } else {
    FUZZ_CHECK(lift_drag.status().message().rfind("fuzz.json: ", 0) == 0);
  }
  return 0;
}
