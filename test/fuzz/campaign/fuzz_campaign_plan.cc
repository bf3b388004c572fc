// libFuzzer harness for campaign plans (lib/campaign/plan.h), the files of
// `samara run` and `samara hil`: any bytes give a Plan or an error naming
// plan.toml, never a crash. What it accepts keeps the promises the runner
// relies on before anything moves: at least one run, each of a known kind
// with steps of finite rates, voltages and durations that are not negative,
// a planned duration that is finite; and the resolved plan — what a log
// carries so that replay needs no other file — parses back to the same runs.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "lib/campaign/plan.h"
#include "test/fuzz/fuzz_check.h"

namespace {

bool FiniteNonNegative(double v) { return std::isfinite(v) && v >= 0.0; }

void CheckRuns(const samara::campaign::Plan& plan) {
  using namespace samara::campaign;
  FUZZ_CHECK(!plan.runs.empty());
  FUZZ_CHECK(std::isfinite(plan.PlannedDurationS()) && plan.PlannedDurationS() >= 0.0);
  for (const PlannedRun& r : plan.runs) {
    FUZZ_CHECK(IsRunKind(r.kind));
    FUZZ_CHECK(!r.config.empty());
    FUZZ_CHECK(r.repeats >= 1);
    FUZZ_CHECK(FiniteNonNegative(r.rest_s) && FiniteNonNegative(r.end_rest_s));
    FUZZ_CHECK(FiniteNonNegative(r.current_limit_A));
    FUZZ_CHECK(std::isfinite(r.PlannedDurationS()));
    FUZZ_CHECK(!r.steps.empty());
    for (const PlanStep& s : r.steps) {
      FUZZ_CHECK(std::isfinite(s.rate_rad_per_s));
      FUZZ_CHECK(!s.voltage_V || std::isfinite(*s.voltage_V));
      FUZZ_CHECK(FiniteNonNegative(s.settle_s) && FiniteNonNegative(s.measure_s));
    }
    if (r.settle.detect) FUZZ_CHECK(FiniteNonNegative(r.settle.timeout_s));
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace samara::campaign;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  // No base folder: a relative geometry path names a file that is not there,
  // which must be one error like any other.
  samara::Result<Plan> plan = ParsePlan(text, "plan.toml", "/nonexistent-fuzz-dir");
  if (!plan.ok()) {
    FUZZ_CHECK(plan.status().message().rfind("plan.toml", 0) == 0);
    return 0;
  }
  CheckRuns(*plan);
  samara::Result<Plan> again = ParsePlan(plan->resolved_toml, "resolved.toml", "");
  FUZZ_CHECK(again.ok());
  CheckRuns(*again);
  FUZZ_CHECK(again->runs.size() == plan->runs.size());
  for (size_t i = 0; i < plan->runs.size(); ++i) {
    const PlannedRun& a = plan->runs[i];
    const PlannedRun& b = again->runs[i];
    FUZZ_CHECK(a.kind == b.kind && a.config == b.config && a.wing == b.wing);
    FUZZ_CHECK(a.steps.size() == b.steps.size() && a.repeats == b.repeats);
    for (size_t k = 0; k < a.steps.size(); ++k) {
      FUZZ_CHECK(a.steps[k].rate_rad_per_s == b.steps[k].rate_rad_per_s);
      FUZZ_CHECK(a.steps[k].voltage_V == b.steps[k].voltage_V);
    }
  }
  FUZZ_CHECK(again->geometry.size() == plan->geometry.size());
  return 0;
}
