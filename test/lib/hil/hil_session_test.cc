// lib/hil's session: trials from windows, mean ± SD over the passed hover
// trials, failed trials reported and never averaged, the flight condition
// against the stated tolerances, sweep points, and the docs/cli.md JSON keys
// with null (never NaN) where a number does not exist.
#include "lib/hil/hil_session.h"

#include <gtest/gtest.h>

#include <cmath>

namespace samara::hil {
namespace {

using reduction::MeanAndSd;
using reduction::MeasureWindow;
using reduction::RunWindows;

MeanAndSd M(double mean, double sd, int n) {
  MeanAndSd m;
  m.mean = mean;
  m.sd = sd;
  m.n = n;
  return m;
}

// A complete 30 s window at (rate, voltage) with the given power and loads.
MeasureWindow Window(int step, double rate, double volts, double power_W, double fz, double tz) {
  MeasureWindow w;
  w.marker.step = step;
  w.marker.kind = "hil";
  w.marker.setpoint_rate_rad_per_s = rate;
  w.marker.setpoint_voltage_V = volts;
  w.marker.planned_duration_s = 30.0;
  w.start_utime = 1'000'000 + step * 40'000'000LL;
  w.end_utime = w.start_utime + 30'000'000;
  w.ended_by_marker = true;
  w.complete = true;
  w.samples = 900;
  w.planned_samples = 900;
  w.power_W = M(power_W, 0.04, 900);
  w.power_voltage_V = M(volts, 0.005, 900);
  w.power_current_A = M(power_W / volts, 0.015, 900);
  for (int a = 0; a < 6; ++a) w.wrench[a] = M(0.0, 0.0025, 30000);
  w.wrench[reduction::kFz] = M(fz, 0.0025, 30000);
  w.wrench[reduction::kTz] = M(tz, 1e-4, 30000);
  w.rate_rad_per_s = M(rate, 0.002, 3000);
  return w;
}

campaign::HilSpec Spec(double mass_kg) {
  campaign::HilSpec s;
  s.mass_kg = mass_kg;
  s.gravity_m_per_s2 = 9.81;
  s.force_tolerance_fraction = 0.05;
  s.yaw_torque_tolerance_Nm = 0.005;
  return s;
}

HilSession Reduce(const RunWindows& w, const campaign::HilSpec& spec) {
  HilRunInput in;
  in.config = "hover";
  in.windows = &w;
  Result<HilSession> s = ReduceHilSession({in}, spec);
  EXPECT_TRUE(s.ok()) << s.status().message();
  return s.ok() ? *s : HilSession{};
}

TEST(HilSession, MeanAndSdOverTrialsAndFlightConditionPass) {
  RunWindows w;
  w.windows = {Window(0, 18.8, 2.53, 4.30, 0.335, 0.001), Window(1, 18.8, 2.53, 4.40, 0.333, 0.0),
               Window(2, 18.8, 2.53, 4.50, 0.331, -0.001)};
  const HilSession s = Reduce(w, Spec(0.034));
  ASSERT_EQ(s.trials.size(), 3u);
  EXPECT_EQ(s.passed_trials, 3);
  EXPECT_EQ(s.failed_trials, 0);
  EXPECT_NEAR(s.power_W, 4.40, 1e-12);
  EXPECT_NEAR(s.power_sd_W, 0.10, 1e-12);  // sample SD of 4.3, 4.4, 4.5
  EXPECT_DOUBLE_EQ(s.revolving_rate_rad_per_s, 18.8);
  EXPECT_DOUBLE_EQ(s.voltage_V, 2.53);
  EXPECT_NEAR(s.weight_N, 0.034 * 9.81, 1e-12);
  EXPECT_TRUE(s.flight.pass);
  EXPECT_NEAR(s.flight.vertical_force_N, 0.333, 1e-12);
  EXPECT_NEAR(s.flight.yaw_torque_Nm, 0.0, 1e-12);
  EXPECT_NEAR(s.flight.force_tolerance_N, 0.05 * 0.034 * 9.81, 1e-12);
  EXPECT_NE(FlightConditionLine(s).find("flight condition: PASS"), std::string::npos)
      << FlightConditionLine(s);
  EXPECT_NE(FlightConditionLine(s).find("4.400 ± 0.100 W over 3 trials"), std::string::npos)
      << FlightConditionLine(s);

  const nlohmann::json j = HilJson(s, "report.html");
  for (const char* k : {"revolving_rate_rad_per_s", "voltage_V", "weight_N", "trials", "power_W",
                        "power_sd_W", "flight_condition", "report"}) {
    EXPECT_TRUE(j.contains(k)) << k;
  }
  ASSERT_EQ(j["trials"].size(), 3u);
  for (const char* k : {"power_W", "power_sd_W", "voltage_V", "current_A", "duration_s",
                        "vertical_force_N", "yaw_torque_Nm"}) {
    EXPECT_TRUE(j["trials"][0][k].is_number()) << k;
  }
  EXPECT_DOUBLE_EQ(j["trials"][1]["power_W"].get<double>(), 4.40);
  EXPECT_DOUBLE_EQ(j["trials"][1]["duration_s"].get<double>(), 30.0);
  for (const char* k :
       {"pass", "vertical_force_N", "weight_N", "yaw_torque_Nm", "force_tolerance_fraction",
        "force_tolerance_N", "yaw_torque_tolerance_Nm"}) {
    EXPECT_TRUE(j["flight_condition"].contains(k)) << k;
  }
  EXPECT_EQ(j["flight_condition"]["pass"], true);
  EXPECT_EQ(j["report"], "report.html");
}

TEST(HilSession, AFaultedTrialIsReportedFailedAndNotAveraged) {
  RunWindows w;
  w.windows = {Window(0, 18.8, 2.53, 4.30, 0.333, 0.0), Window(1, 18.8, 2.53, 4.50, 0.333, 0.0),
               Window(2, 18.8, 2.53, 2.00, 0.333, 0.0)};
  // Trial 3: the supply switched off 12 s in (what lib/reduction reports
  // when a fault's safe stop cuts the window).
  w.windows[2].cut_by = "supply output off";
  w.windows[2].end_utime = w.windows[2].start_utime + 12'000'000;
  w.windows[2].complete = false;
  const HilSession s = Reduce(w, Spec(0.034));
  ASSERT_EQ(s.trials.size(), 3u);
  EXPECT_EQ(s.passed_trials, 2);
  EXPECT_EQ(s.failed_trials, 1);
  EXPECT_FALSE(s.trials[2].ok);
  EXPECT_NE(s.trials[2].failure.find("supply output off"), std::string::npos);
  EXPECT_NEAR(s.power_W, 4.40, 1e-12);  // 2.00 W is not in it
  EXPECT_NEAR(s.power_sd_W, std::sqrt(0.02), 1e-12);
  const nlohmann::json j = HilJson(s);
  EXPECT_EQ(j["trials"][2]["ok"], false);
  EXPECT_EQ(j["trials_failed"], 1);
  EXPECT_NE(FlightConditionLine(s).find("1 failed"), std::string::npos);
}

TEST(HilSession, OneTrialHasNoSdAndTheJsonSaysNullNotNaN) {
  RunWindows w;
  w.windows = {Window(0, 18.8, 2.53, 4.30, 0.333, 0.0), Window(1, 18.8, 2.53, 1.0, 0.2, 0.0)};
  w.windows[1].ended_by_marker = false;  // the log ends inside it
  w.windows[1].complete = false;
  const HilSession s = Reduce(w, Spec(0.034));
  EXPECT_EQ(s.passed_trials, 1);
  EXPECT_TRUE(std::isnan(s.power_sd_W));
  const nlohmann::json j = HilJson(s);
  EXPECT_TRUE(j["power_sd_W"].is_null());
  EXPECT_DOUBLE_EQ(j["power_W"].get<double>(), 4.30);
  EXPECT_EQ(j.dump().find("NaN"), std::string::npos);
  EXPECT_NE(FlightConditionLine(s).find("from 1 trial (no SD)"), std::string::npos);
}

TEST(HilSession, PlannedTrialsThatNeverRanAreFailed) {
  RunWindows w;
  w.windows = {Window(0, 18.8, 2.53, 4.30, 0.333, 0.0)};
  w.planned_steps = 3;
  w.missing_steps = {1, 2};
  campaign::PlannedRun planned;
  campaign::PlanStep step;
  step.rate_rad_per_s = 18.8;
  step.voltage_V = 2.53;
  step.measure_s = 30.0;
  planned.steps = {step};
  planned.repeats = 3;
  HilRunInput in;
  in.config = "hover";
  in.windows = &w;
  in.planned = &planned;
  Result<HilSession> s = ReduceHilSession({in}, Spec(0.034));
  ASSERT_TRUE(s.ok()) << s.status().message();
  ASSERT_EQ(s->trials.size(), 3u);
  EXPECT_EQ(s->passed_trials, 1);
  EXPECT_EQ(s->failed_trials, 2);
  EXPECT_NE(s->trials[2].failure.find("not run"), std::string::npos);
}

TEST(HilSession, FlightConditionFailsForARobotTheWingsCannotCarry) {
  RunWindows w;
  w.windows = {Window(0, 18.8, 2.53, 4.4, 0.333, 0.0), Window(1, 18.8, 2.53, 4.4, 0.333, 0.0)};
  const HilSession heavy = Reduce(w, Spec(0.060));  // 0.589 N against 0.333 N
  EXPECT_FALSE(heavy.flight.pass);
  EXPECT_FALSE(heavy.flight.force_ok);
  EXPECT_TRUE(heavy.flight.torque_ok);
  EXPECT_NE(FlightConditionLine(heavy).find("flight condition: FAIL"), std::string::npos);
  // Within 5 %: 0.333 N carries 33.0–36.0 g.
  EXPECT_TRUE(Reduce(w, Spec(0.0355)).flight.pass);
  EXPECT_FALSE(Reduce(w, Spec(0.0365)).flight.pass);
  // A net yaw torque: the robot would spin up.
  RunWindows spinning;
  spinning.windows = {Window(0, 18.8, 2.53, 4.4, 0.333, 0.0060)};
  const HilSession spin = Reduce(spinning, Spec(0.034));
  EXPECT_FALSE(spin.flight.pass);
  EXPECT_FALSE(spin.flight.torque_ok);
}

TEST(HilSession, OtherSetpointsAreSweepPointsNotTrials) {
  RunWindows w;
  w.windows = {Window(0, 18.8, 2.53, 4.4, 0.333, 0.0), Window(1, 18.8, 2.53, 4.4, 0.333, 0.0),
               Window(2, 10.0, 2.53, 5.0, 0.1, 0.02), Window(3, 25.0, 2.53, 4.0, 0.6, -0.02),
               Window(4, 18.8, 2.2, 3.5, 0.333, -0.01)};
  campaign::HilSpec spec = Spec(0.034);
  spec.hover_rate_rad_per_s = 18.8;
  spec.hover_voltage_V = 2.53;
  const HilSession s = Reduce(w, spec);
  EXPECT_EQ(s.trials.size(), 2u);
  EXPECT_EQ(s.sweep_trials.size(), 3u);
  ASSERT_EQ(s.sweep.size(), 4u);  // hover, 10, 25 rad/s at 2.53 V; 18.8 rad/s at 2.2 V
  EXPECT_TRUE(s.swept_rate());
  EXPECT_TRUE(s.swept_voltage());  // 2.2 V and 2.53 V at 18.8 rad/s
  EXPECT_DOUBLE_EQ(s.sweep[0].set_voltage_V, 2.2);
  EXPECT_DOUBLE_EQ(s.sweep[1].set_rate_rad_per_s, 10.0);
  EXPECT_TRUE(s.sweep[2].hover);
  EXPECT_EQ(s.sweep[2].trials, 2);
  // One trial at a sweep point: its SD is the trial's own sample SD.
  EXPECT_DOUBLE_EQ(s.sweep[1].power_sd_W, 0.04);
}

TEST(HilSession, NoHoverWindowIsNotFound) {
  RunWindows w;
  w.windows = {Window(0, 10.0, 2.53, 4.4, 0.333, 0.0)};
  campaign::HilSpec spec = Spec(0.034);
  spec.hover_rate_rad_per_s = 18.8;
  HilRunInput in;
  in.windows = &w;
  Result<HilSession> s = ReduceHilSession({in}, spec);
  EXPECT_EQ(s.status().code(), StatusCode::kNotFound);
  EXPECT_FALSE(ReduceHilSession({}, spec).ok());
}

}  // namespace
}  // namespace samara::hil
