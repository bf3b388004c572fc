// libFuzzer harness for the rig-file parser (datasets/rigs/README.md): any
// bytes give a RigFile or a Status naming the file, never a crash. What it
// accepts keeps the promises `samara drive` relies on before anything
// moves: every limit finite and of the right sign, every step within the
// limits, phases no longer than kMaxPhaseS, a schedule no longer than
// kMaxScheduleS, and — when the ramp check passes — a phase list (spin-down
// included) of finite, bounded durations the runner can walk through.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "drivers/runtime/experiment.h"
#include "drivers/runtime/rig_file.h"
#include "test/fuzz/fuzz_check.h"

namespace {

bool FiniteNonNegative(double v) { return std::isfinite(v) && v >= 0.0; }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace samara::runtime;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  samara::Result<RigFile> rig = ParseRigFile(text, "fuzz.toml");
  if (!rig.ok()) {
    FUZZ_CHECK(rig.status().message().find("fuzz.toml") != std::string::npos);
    return 0;
  }
  const SafetyLimits& l = rig->limits;
  FUZZ_CHECK(FiniteNonNegative(l.max_turntable_rate_rad_per_s));
  FUZZ_CHECK(FiniteNonNegative(l.max_turntable_accel_rad_per_s2) &&
             l.max_turntable_accel_rad_per_s2 > 0.0);
  FUZZ_CHECK(FiniteNonNegative(l.max_supply_voltage_V));
  FUZZ_CHECK(FiniteNonNegative(l.max_supply_current_A));
  FUZZ_CHECK(FiniteNonNegative(l.command_timeout_s) && l.command_timeout_s > 0.0);
  for (const DeviceSpec& d : rig->devices) {
    FUZZ_CHECK(!d.name.empty() && !d.scheme.empty());
    FUZZ_CHECK(d.uri.find("://") == d.scheme.size());
    FUZZ_CHECK(std::isfinite(d.publish_rate_Hz) && d.publish_rate_Hz <= 1000.0);
    FUZZ_CHECK(FiniteNonNegative(d.sensor_timeout_s) && d.sensor_timeout_s > 0.0);
  }
  if (rig->sim) {
    const samara::sim::SimParams& p = *rig->sim;
    FUZZ_CHECK(FiniteNonNegative(p.time_scale) && std::isfinite(p.beta_rad));
    FUZZ_CHECK(p.wing_r_m.size() == p.wing_chord_m.size());
    for (double v : p.wing_r_m) FUZZ_CHECK(std::isfinite(v));
    for (double v : p.wing_chord_m) FUZZ_CHECK(std::isfinite(v));
    for (double v : {p.C_L0, p.C_L1, p.C_D0, p.C_D1, p.rho_kg_per_m3, p.k_m_V_s_per_rad, p.R_m_ohm,
                     p.c1, p.c2, p.c3, p.kappa_p, p.r_p_m, p.r_m_m, p.arm_m}) {
      FUZZ_CHECK(std::isfinite(v));
    }
  }
  if (!rig->experiment) return 0;
  const Experiment& e = *rig->experiment;
  FUZZ_CHECK(!e.steps.empty());
  FUZZ_CHECK(e.repeats >= 1 && e.repeats <= 1000);
  FUZZ_CHECK(e.supply_channel == 1 || e.supply_channel == 2);
  FUZZ_CHECK(FiniteNonNegative(e.rest_s) && e.rest_s <= kMaxPhaseS);
  FUZZ_CHECK(FiniteNonNegative(e.end_rest_s) && e.end_rest_s <= kMaxPhaseS);
  FUZZ_CHECK(FiniteNonNegative(e.current_limit_A) && e.current_limit_A <= l.max_supply_current_A);
  for (const ExperimentStep& s : e.steps) {
    FUZZ_CHECK(FiniteNonNegative(s.rate_rad_per_s) &&
               s.rate_rad_per_s <= l.max_turntable_rate_rad_per_s);
    if (s.voltage_V) {
      FUZZ_CHECK(FiniteNonNegative(*s.voltage_V) && *s.voltage_V <= l.max_supply_voltage_V);
    }
    FUZZ_CHECK(FiniteNonNegative(s.settle_s) && s.settle_s <= kMaxPhaseS);
    FUZZ_CHECK(FiniteNonNegative(s.measure_s) && s.measure_s > 0.0 && s.measure_s <= kMaxPhaseS);
  }
  const double duration_s = e.DurationS();
  FUZZ_CHECK(FiniteNonNegative(duration_s) && duration_s <= kMaxScheduleS);

  if (!CheckRampTimes(e, l).ok()) return 0;
  // What `samara drive` runs: the phases with the spin-down at the rig's
  // acceleration limit. Its ramp is at most the sum of the checked ramps.
  const auto phases = BuildPhases(e, l.max_turntable_accel_rad_per_s2);
  FUZZ_CHECK(phases.size() == 2 * e.steps.size() * static_cast<size_t>(e.repeats) + 2 ||
             phases.size() == 2 * e.steps.size() * static_cast<size_t>(e.repeats) + 3);
  double total_s = 0.0;
  for (const ExperimentPhase& p : phases) {
    FUZZ_CHECK(FiniteNonNegative(p.duration_s));
    FUZZ_CHECK(p.duration_s <= duration_s + kSpinDownMarginS);
    total_s += p.duration_s;
  }
  FUZZ_CHECK(total_s <= 2.0 * duration_s + kSpinDownMarginS);
  return 0;
}
