// Rig files: the shipped ones load, and bad ones fail with the key and its
// file:line:column before anything is created or moved.
#include "drivers/runtime/rig_file.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <string>

#include "drivers/runtime/backend_registry.h"
#include "drivers/runtime/experiment.h"

namespace samara::runtime {
namespace {

const char kMinimal[] = R"([rig]
name = "t"
[limits]
max_turntable_rate_rad_per_s = 40.0
max_turntable_accel_rad_per_s2 = 10.0
max_supply_voltage_V = 3.0
max_supply_current_A = 2.0
command_timeout_s = 0.5
[devices.load_cell]
kind = "force_torque"
uri = "sim://"
[devices.turntable]
kind = "turntable"
uri = "sim://"
[sim]
payload = "prop"
)";

Status ParseError(const std::string& text) {
  Result<RigFile> r = ParseRigFile(text, "rig.toml");
  return r.ok() ? Status::Ok() : r.status();
}

void ExpectError(const std::string& text, StatusCode code, const std::string& fragment) {
  const Status s = ParseError(text);
  ASSERT_FALSE(s.ok()) << "expected an error containing: " << fragment;
  EXPECT_EQ(s.code(), code) << s.ToString();
  EXPECT_NE(s.message().find(fragment), std::string::npos) << s.message();
}

TEST(RigFile, ShippedRigsLoad) {
  for (const char* name : {"sim_wing.toml", "sim_prop.toml", "sim_motor.toml", "sim_hil.toml", "real_example.toml"}) {
    Result<RigFile> r = LoadRigFile(std::string(SAMARA_DATASETS_DIR) + "/rigs/" + name);
    ASSERT_TRUE(r.ok()) << name << ": " << r.status().ToString();
    EXPECT_FALSE(r->name.empty());
    if (r->experiment) {
      EXPECT_TRUE(CheckRampTimes(*r->experiment, r->limits).ok()) << name;
    }
  }
  Result<RigFile> wing = LoadRigFile(std::string(SAMARA_DATASETS_DIR) + "/rigs/sim_wing.toml");
  ASSERT_TRUE(wing.ok());
  ASSERT_TRUE(wing->experiment.has_value());
  EXPECT_GE(wing->experiment->steps.size(), 4u);
  EXPECT_LE(wing->experiment->steps.size(), 6u);
  EXPECT_NEAR(wing->experiment->steps.front().rate_rad_per_s, 6.283, 1e-3);
  EXPECT_NEAR(wing->experiment->steps.back().rate_rad_per_s, 43.982, 1e-3);
  EXPECT_NE(wing->Find(DeviceKind::kSupply), nullptr);
}

TEST(RigFile, MinimalParses) {
  Result<RigFile> r = ParseRigFile(kMinimal, "rig.toml");
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->devices.size(), 2u);
  EXPECT_EQ(r->limits.max_supply_voltage_V, 3.0);
  EXPECT_TRUE(r->limits.start_command_guard);
  ASSERT_NE(r->Find(DeviceKind::kTurntable), nullptr);
  EXPECT_EQ(r->Find(DeviceKind::kTurntable)->publish_rate_Hz, 50.0);
  EXPECT_EQ(r->Find(DeviceKind::kForceTorque)->scheme, "sim");
}

TEST(RigFile, SyntaxErrorsNameLineAndColumn) {
  ExpectError("[rig]\nname = \"x\n", StatusCode::kInvalidArgument, "rig.toml:2:");
}

TEST(RigFile, MissingDeviceKind) {
  std::string t = kMinimal;
  t.replace(t.find("kind = \"turntable\"\n"), 19, "");
  ExpectError(t, StatusCode::kNotFound, "rig.toml:12:1: [devices.turntable]: missing key 'kind'");
}

TEST(RigFile, UnknownDeviceKindAndKeys) {
  std::string t = kMinimal;
  t.replace(t.find("\"turntable\""), 11, "\"spinner\"");
  ExpectError(t, StatusCode::kInvalidArgument, "rig.toml:13:8: devices.turntable.kind: unknown device kind 'spinner'");
  ExpectError(std::string(kMinimal) + "[bogus]\n", StatusCode::kInvalidArgument, "bogus: unknown key");
  std::string lim = kMinimal;
  lim.replace(lim.find("command_timeout_s = 0.5\n"), 24, "");
  ExpectError(lim, StatusCode::kNotFound, "missing key 'command_timeout_s'");
}

TEST(RigFile, BadUriAndSecondDeviceOfAKind) {
  std::string t = kMinimal;
  t.replace(t.find("uri = \"sim://\"\n[devices.turntable]"), 14, "uri = \"sim\"");
  ExpectError(t, StatusCode::kInvalidArgument, "devices.load_cell.uri: 'sim' is not a URI");
  ExpectError(std::string(kMinimal).replace(std::string(kMinimal).find("[sim]"), 5,
                                            "[devices.other]\nkind = \"turntable\"\nuri = \"sim://\"\n[sim]"),
              StatusCode::kInvalidArgument, "a second turntable device");
}

TEST(RigFile, SimDeviceNeedsSimTable) {
  std::string t = kMinimal;
  t.resize(t.find("[sim]"));
  ExpectError(t, StatusCode::kNotFound, "a sim:// device needs a [sim] table");
}

TEST(RigFile, ScheduleOverALimitIsRefusedBeforeAnythingMoves) {
  const std::string base = std::string(kMinimal) + "[experiment]\n[[experiment.steps]]\n";
  ExpectError(base + "rate_rad_per_s = 50.0\n", StatusCode::kOutOfRange,
              "rig.toml:19:18: experiment.steps[0].rate_rad_per_s: 50 rad/s exceeds limits.max_turntable_rate_rad_per_s");
  ExpectError(base + "voltage_V = 3.5\n", StatusCode::kOutOfRange, "experiment.steps[0].voltage_V: 3.5 V outside");
  ExpectError(std::string(kMinimal) + "[experiment]\ncurrent_limit_A = 2.5\n[[experiment.steps]]\n",
              StatusCode::kOutOfRange, "experiment.current_limit_A: 2.5 A exceeds");
  // A voltage needs a supply in the rig.
  ExpectError(base + "voltage_V = 1.0\n", StatusCode::kFailedPrecondition, "the rig has no supply");
  ExpectError(std::string(kMinimal) + "[experiment]\n", StatusCode::kNotFound, "needs at least one [[experiment.steps]]");
}

// Schedules that cannot run as written are refused before anything moves,
// each with the position of the value at fault.
TEST(RigFile, ImpossibleSchedulesAreRefused) {
  const std::string base = std::string(kMinimal) + "[experiment]\n[[experiment.steps]]\n";
  // Reverse rotation: refused, not run to the end for nothing to use it.
  ExpectError(base + "rate_rad_per_s = -5.0\n", StatusCode::kOutOfRange,
              "rig.toml:19:18: experiment.steps[0].rate_rad_per_s: -5 rad/s is negative; a schedule turns one way only");
  // 1e308 s does not fit the µs clock: the window would end at once.
  ExpectError(base + "rate_rad_per_s = 5.0\nmeasure_s = 1e308\n", StatusCode::kOutOfRange,
              "rig.toml:20:13: experiment.steps[0].measure_s: 1e+308 s is longer than a phase may be (1000000 s");
  ExpectError(base + "settle_s = 2e6\n", StatusCode::kOutOfRange,
              "rig.toml:19:12: experiment.steps[0].settle_s: 2000000 s is longer than a phase may be");
  ExpectError(std::string(kMinimal) + "[experiment]\nrest_s = 1e7\n[[experiment.steps]]\n", StatusCode::kOutOfRange,
              "rig.toml:18:10: experiment.rest_s: 10000000 s is longer than a phase may be");
  ExpectError(std::string(kMinimal) + "[experiment]\nend_rest_s = 1e7\n[[experiment.steps]]\n",
              StatusCode::kOutOfRange, "rig.toml:18:14: experiment.end_rest_s: 10000000 s is longer");
  // Each phase within bounds, the whole over them: 1000 × 2 × 1e5 s.
  ExpectError(std::string(kMinimal) + "[experiment]\nrepeats = 1000\n[[experiment.steps]]\nmeasure_s = 1e5\n"
                                      "[[experiment.steps]]\nmeasure_s = 1e5\n",
              StatusCode::kOutOfRange, "rig.toml:17:1: [experiment]: the schedule lasts 2e+08 s, longer than 100000000 s");
  // A voltage the supply could never deliver current at.
  std::string with_supply = kMinimal;
  with_supply.replace(with_supply.find("[sim]"), 5, "[devices.supply]\nkind = \"supply\"\nuri = \"sim://\"\n[sim]");
  ExpectError(with_supply + "[experiment]\ncurrent_limit_A = 0\n[[experiment.steps]]\nvoltage_V = 2.0\n",
              StatusCode::kOutOfRange,
              "rig.toml:23:13: experiment.steps[0].voltage_V: 2 V with a current limit of 0 A");
  // Zero volts at 0 A and rate 0 are fine.
  EXPECT_TRUE(ParseError(with_supply + "[experiment]\ncurrent_limit_A = 0\n[[experiment.steps]]\nvoltage_V = 0.0\n").ok());
  EXPECT_TRUE(ParseError(base + "rate_rad_per_s = 0.0\n").ok());
}

TEST(RigFile, SettleShorterThanTheRampIsRefused) {
  Result<RigFile> r = ParseRigFile(std::string(kMinimal) +
                                       "[experiment]\n[[experiment.steps]]\nrate_rad_per_s = 30.0\nsettle_s = 2.0\n",
                                   "rig.toml");
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  const Status s = CheckRampTimes(*r->experiment, r->limits);
  EXPECT_EQ(s.code(), StatusCode::kOutOfRange);
  EXPECT_NE(s.message().find("rig.toml:18:1: experiment.steps: settle_s = 2 s is shorter than the 3.00 s ramp"),
            std::string::npos)
      << s.message();
}

TEST(RigFile, RunKindIsNamedOrComesFromThePayload) {
  const std::string steps = "[[experiment.steps]]\nrate_rad_per_s = 10.0\n";
  Result<RigFile> from_payload = ParseRigFile(std::string(kMinimal) + "[experiment]\n" + steps, "rig.toml");
  ASSERT_TRUE(from_payload.ok()) << from_payload.status().ToString();
  EXPECT_EQ(from_payload->experiment->kind, "prop");
  Result<RigFile> named = ParseRigFile(std::string(kMinimal) + "[experiment]\nkind = \"tare\"\n" + steps, "rig.toml");
  ASSERT_TRUE(named.ok()) << named.status().ToString();
  EXPECT_EQ(named->experiment->kind, "tare");
  ExpectError(std::string(kMinimal) + "[experiment]\nkind = \"flutter\"\n" + steps, StatusCode::kInvalidArgument,
              "rig.toml:18:8: experiment.kind: unknown run kind 'flutter'");
}

TEST(RigFile, ControlIsOffUnlessAskedAndStrict) {
  Result<RigFile> plain = ParseRigFile(kMinimal, "rig.toml");
  ASSERT_TRUE(plain.ok());
  EXPECT_FALSE(plain->control.external);
  EXPECT_EQ(plain->control.max_clock_skew_s, 0.1);
  Result<RigFile> on = ParseRigFile(
      std::string(kMinimal) +
          "[control]\nexternal = true\nkey_file = \"keys/rig.key\"\nmax_clock_skew_s = 0.05\n",
      "benches/rig.toml");
  ASSERT_TRUE(on.ok()) << on.status().ToString();
  EXPECT_TRUE(on->control.external);
  EXPECT_EQ(on->control.key_file, "benches/keys/rig.key");  // next to the rig file
  EXPECT_EQ(on->control.max_clock_skew_s, 0.05);
  Result<RigFile> abs =
      ParseRigFile(std::string(kMinimal) + "[control]\nexternal = true\nkey_file = \"/etc/k\"\n",
                   "benches/rig.toml");
  ASSERT_TRUE(abs.ok());
  EXPECT_EQ(abs->control.key_file, "/etc/k");
  const int line =
      static_cast<int>(std::count(kMinimal, kMinimal + std::strlen(kMinimal), '\n')) + 2;
  const std::string unknown = std::string(kMinimal) + "[control]\nexternal = true\nkey = \"k\"\n";
  ExpectError(unknown, StatusCode::kInvalidArgument, "control.key: unknown key");
  EXPECT_EQ(ParseError(unknown).message().rfind("rig.toml:" + std::to_string(line + 1) + ":", 0),
            0u)
      << ParseError(unknown).message();
  ExpectError(std::string(kMinimal) + "[control]\nexternal = true\n", StatusCode::kNotFound,
              "needs key_file");
  ExpectError(std::string(kMinimal) + "[control]\nexternal = \"yes\"\nkey_file = \"k\"\n",
              StatusCode::kInvalidArgument, "control.external");
  ExpectError(std::string(kMinimal) + "[control]\nmax_clock_skew_s = -1\n", StatusCode::kOutOfRange,
              "control.max_clock_skew_s");
}

TEST(RigFile, MissingFile) {
  Result<RigFile> r = LoadRigFile("/nonexistent/rig.toml");
  EXPECT_EQ(r.status().code(), StatusCode::kNotFound);
}

TEST(BackendRegistry, UnknownSchemeAndKindMismatch) {
  std::string t = kMinimal;
  t.replace(t.find("uri = \"sim://\"\n[devices.turntable]"), 14, "uri = \"warp://x\"");
  Result<RigFile> r = ParseRigFile(t, "rig.toml");
  ASSERT_TRUE(r.ok());
  BackendRegistry reg = BackendRegistry::Default();
  BackendContext ctx;
  Result<std::unique_ptr<drivers::LifecycleDevice>> d = reg.Create(r->devices[0], ctx);
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.status().code(), StatusCode::kNotFound);
  EXPECT_NE(d.status().message().find("rig.toml:11:7: devices.load_cell.uri: unknown URI scheme 'warp://'"),
            std::string::npos)
      << d.status().message();
  EXPECT_NE(d.status().message().find("sim://"), std::string::npos);
  // sim:// without a rig.
  Result<std::unique_ptr<drivers::LifecycleDevice>> s = reg.Create(r->devices[1], ctx);
  EXPECT_EQ(s.status().code(), StatusCode::kFailedPrecondition);
}

TEST(Experiment, PhasesAndRunnerTiming) {
  Experiment e;
  e.rest_s = 1.0;
  e.end_rest_s = 2.0;
  e.repeats = 2;
  e.steps = {{10.0, std::nullopt, 1.0, 3.0, ""}, {20.0, 1.5, 1.0, 3.0, ""}};
  const auto phases = BuildPhases(e);
  ASSERT_EQ(phases.size(), 1u + 2 * 2 * 2 + 1);
  EXPECT_TRUE(phases[0].bias_at_start);
  EXPECT_EQ(phases[4].step, 1);
  EXPECT_EQ(phases[4].voltage_V.value(), 1.5);
  EXPECT_EQ(phases[5].step, 2);  // the repeat continues the count
  EXPECT_DOUBLE_EQ(e.DurationS(), 1.0 + 2 * 8.0 + 2.0);
  ExperimentRunner run(e);
  ASSERT_TRUE(run.Update(0).has_value());           // rest begins
  EXPECT_FALSE(run.Update(999'999).has_value());
  auto p = run.Update(1'000'000);                   // settle of step 0
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(p->phase, 1);
  EXPECT_EQ(p->rate_rad_per_s, 10.0);
  EXPECT_FALSE(run.done());
  auto d = run.Update(19'000'000);
  ASSERT_TRUE(d.has_value());
  EXPECT_EQ(d->phase, 3);
  EXPECT_TRUE(run.done());
  EXPECT_FALSE(run.Update(20'000'000).has_value());
}

TEST(Experiment, SpinDownPrecedesTheFinalRest) {
  Experiment e;
  e.steps = {{10.0, std::nullopt, 2.0, 3.0, ""}, {40.0, 1.5, 4.0, 3.0, ""}};
  const auto phases = BuildPhases(e, /*max_accel_rad_per_s2=*/10.0);
  ASSERT_EQ(phases.size(), 1u + 2 * 2 + 1 + 1);
  const ExperimentPhase& spin_down = phases[phases.size() - 2];
  EXPECT_EQ(spin_down.phase, 1);  // SETTLE: not used by the reduction
  EXPECT_EQ(spin_down.rate_rad_per_s, 0.0);
  EXPECT_FALSE(spin_down.voltage_V.has_value());
  EXPECT_DOUBLE_EQ(spin_down.duration_s, 40.0 / 10.0 + kSpinDownMarginS);
  EXPECT_EQ(phases.back().phase, 0);  // REST
}

}  // namespace
}  // namespace samara::runtime
