// The simulated bench against its own truth: settled means against
// C_T Ω² and C_Q Ω² from lib/models, bias drift, seed determinism, the
// propeller and motor electrics at docs/models.md §10's operating points, and the
// injected faults.
#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "drivers/sim/sim_devices.h"
#include "drivers/sim/sim_params.h"
#include "drivers/sim/sim_rig.h"
#include "lib/models/revolving_wing.h"
#include "lib/models/wing_geometry.h"

namespace samara::sim {
namespace {

using drivers::ForceTorqueSample;
using std::chrono::microseconds;

SimParams WingParams() {
  SimParams p;
  p.payload = Payload::kWing;
  p.seed = 11;
  p.wing_r_m = {0.03, 0.08, 0.15, 0.22, 0.27, 0.30};
  p.wing_chord_m = {0.05, 0.075, 0.085, 0.08, 0.065, 0.04};
  p.beta_rad = 20.0 * std::numbers::pi / 180.0;
  return p;
}

SimParams PropParams() {
  SimParams p;
  p.payload = Payload::kProp;
  p.seed = 5;
  return p;
}

struct Mean6 {
  std::array<double, 6> mean{};
  size_t n = 0;
};

Mean6 MeanOf(const std::vector<ForceTorqueSample>& v) {
  Mean6 m;
  for (const auto& s : v) {
    for (int i = 0; i < 3; ++i) m.mean[i] += s.force_N[i];
    for (int i = 0; i < 3; ++i) m.mean[3 + i] += s.torque_Nm[i];
  }
  m.n = v.size();
  for (double& x : m.mean) x /= static_cast<double>(std::max<size_t>(1, m.n));
  return m;
}

toml::table Settings(std::initializer_list<std::pair<std::string, int64_t>> kv) {
  toml::table t;
  for (const auto& [k, v] : kv) t.insert(k, v);
  return t;
}

TEST(SimRig, WingCoefficientsComeFromLibModels) {
  const SimParams p = WingParams();
  auto rig = SimRig::Create(p, 0);
  ASSERT_TRUE(rig.ok()) << rig.status().ToString();
  auto geometry = models::WingGeometry::FromStations("w", p.wing_r_m, p.wing_chord_m);
  ASSERT_TRUE(geometry.ok());
  auto c = models::PredictWingCoefficients(*geometry, {p.C_L0, p.C_L1, p.C_D0, p.C_D1}, p.beta_rad);
  ASSERT_TRUE(c.ok());
  EXPECT_DOUBLE_EQ((*rig)->C_T(), c->C_T);
  EXPECT_DOUBLE_EQ((*rig)->C_Q(), c->C_Q);
  EXPECT_GT(c->C_T, 0.0);
  EXPECT_GT(c->C_Q, 0.0);
}

TEST(SimRig, SettledMeansMatchThrustAndTorqueWithinNoise) {
  SimParams p = WingParams();
  auto rig_or = SimRig::Create(p, 1'700'000'000'000'000);
  ASSERT_TRUE(rig_or.ok());
  SimRig& rig = **rig_or;
  auto ft = CreateSimForceTorqueSensor(&rig, "load_cell", Settings({{"rate_Hz", 1000}}), "test");
  ASSERT_TRUE(ft.ok()) << ft.status().ToString();
  ASSERT_TRUE((*ft)->Configure().ok());
  ASSERT_TRUE((*ft)->Start().ok());
  ASSERT_TRUE((*ft)->Bias().ok());  // at rest
  const double omega = 8.0 * std::numbers::pi;
  rig.CommandTurntable(omega);
  std::vector<ForceTorqueSample> samples;
  rig.AdvanceTo(5'000'000);  // 5 s settle, 16 time constants
  (void)(*ft)->Read(microseconds(0), &samples);
  samples.clear();
  for (int64_t t = 6'000'000; t <= 25'000'000; t += 1'000'000) {  // 20 s window, read each second
    rig.AdvanceTo(t);
    ASSERT_TRUE((*ft)->Read(microseconds(0), &samples).ok());
  }
  EXPECT_EQ((*ft)->counters().dropped, 0u);
  ASSERT_EQ(samples.size(), 20000u);
  const Mean6 m = MeanOf(samples);
  const double n = static_cast<double>(m.n);
  // Tolerance: 5 standard errors of the mean plus the bias drift since the
  // bias (25 s at the configured drift rate).
  const double tol_torque = 5.0 * p.torque_noise_Nm / std::sqrt(n) + 25.0 * p.bias_drift_Nm_per_s;
  const double tol_force = 5.0 * p.force_noise_N / std::sqrt(n) + 25.0 * p.bias_drift_N_per_s;
  const double thrust = rig.C_T() * omega * omega;
  const double torque = rig.C_Q() * omega * omega;
  EXPECT_NEAR(m.mean[3] / p.arm_m, thrust, tol_torque / p.arm_m);  // thrust from the Tx moment
  EXPECT_NEAR(m.mean[2], thrust, tol_force);
  EXPECT_NEAR(m.mean[5], torque, tol_torque);
  EXPECT_NEAR(m.mean[4], 0.0, tol_torque);
  // The noise is at the configured level.
  double var = 0.0;
  for (const auto& s : samples) var += std::pow(s.torque_Nm[2] - m.mean[5], 2);
  EXPECT_NEAR(std::sqrt(var / n), p.torque_noise_Nm, 0.05 * p.torque_noise_Nm);
}

TEST(SimRig, ThrustSignAndAxisFollowSettings) {
  SimParams p = WingParams();
  p.thrust_axis = CellAxis::kTy;
  p.thrust_sign = -1.0;
  p.torque_sign = -1.0;
  auto rig = SimRig::Create(p, 0);
  ASSERT_TRUE(rig.ok());
  (*rig)->CommandTurntable(10.0);
  (*rig)->AdvanceTo(10'000'000);
  const auto load = (*rig)->CellLoad();
  EXPECT_EQ(load[3], 0.0);
  EXPECT_LT(load[4], 0.0);
  EXPECT_NEAR(load[4], -(*rig)->C_T() * 100.0 * p.arm_m, 1e-6);
  EXPECT_LT(load[5], 0.0);
}

TEST(SimRig, BiasDriftsLinearlyAfterSoftwareBias) {
  SimParams p = WingParams();
  p.force_noise_N = 0.0;
  p.torque_noise_Nm = 0.0;
  p.bias_drift_N_per_s = 1e-4;
  auto rig = SimRig::Create(p, 0);
  ASSERT_TRUE(rig.ok());
  (*rig)->BiasCell();
  for (double v : (*rig)->CellReading()) EXPECT_EQ(v, 0.0);
  (*rig)->AdvanceTo(100'000'000);
  const auto at100 = (*rig)->CellReading();
  (*rig)->AdvanceTo(200'000'000);
  const auto at200 = (*rig)->CellReading();
  double largest = 0.0;
  for (int i = 0; i < 3; ++i) {
    EXPECT_LE(std::abs(at100[i]), 100.0 * p.bias_drift_N_per_s + 1e-12);
    EXPECT_NEAR(at200[i], 2.0 * at100[i], 1e-12);  // linear in time
    largest = std::max(largest, std::abs(at100[i]));
  }
  EXPECT_GT(largest, 1e-3);  // seed 11 draws a drift well above zero
}

std::vector<ForceTorqueSample> RunSeeded(uint64_t seed) {
  SimParams p = WingParams();
  p.seed = seed;
  auto rig = SimRig::Create(p, 42);
  auto ft = CreateSimForceTorqueSensor(rig->get(), "load_cell", Settings({{"rate_Hz", 7000}}), "test");
  EXPECT_TRUE((*ft)->Configure().ok() && (*ft)->Start().ok());
  std::vector<ForceTorqueSample> out;
  (*rig)->CommandTurntable(5.0);
  (*rig)->AdvanceTo(300'000);
  (*rig)->CommandTurntable(20.0);
  (*rig)->AdvanceTo(1'000'000);
  EXPECT_TRUE((*ft)->Read(microseconds(0), &out).ok());
  return out;
}

TEST(SimRig, SameSeedSameSamplesOtherSeedOtherSamples) {
  const auto a = RunSeeded(3), b = RunSeeded(3), c = RunSeeded(4);
  ASSERT_EQ(a.size(), 7000u);  // 7 kHz for one simulated second
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].time.sample_utime, b[i].time.sample_utime);
    ASSERT_EQ(a[i].torque_Nm, b[i].torque_Nm);
    ASSERT_EQ(a[i].force_N, b[i].force_N);
  }
  EXPECT_NE(a[100].torque_Nm[2], c[100].torque_Nm[2]);
  // Time stamps: exactly the 7 kHz grid, 142 or 143 µs apart.
  for (size_t i = 1; i < a.size(); ++i) {
    const int64_t d = a[i].time.sample_utime - a[i - 1].time.sample_utime;
    ASSERT_TRUE(d == 142 || d == 143) << d;
  }
}

TEST(SimRig, PropellerStaticPointMatchesPaperlikeTable) {
  // docs/models.md §10: 2.75 V → ω 1932.1 rad/s, thrust 100.0 mN, 1.700 A per motor.
  SimParams p = PropParams();
  auto rig_or = SimRig::Create(p, 0);
  ASSERT_TRUE(rig_or.ok()) << rig_or.status().ToString();
  SimRig& rig = **rig_or;
  rig.SetSupplyVoltage(1, 2.75);
  rig.SetSupplyCurrentLimit(1, 5.0);  // above the draw: constant-voltage mode
  rig.SetSupplyOutput(true);
  rig.AdvanceTo(2'000'000);  // 40 motor time constants
  EXPECT_NEAR(rig.motor_omega_rad_per_s(), 1932.1, 1.0);
  EXPECT_NEAR(rig.propeller_thrust_N(), 0.1000, 0.0005);
  EXPECT_NEAR(rig.OutputCurrent(1), 2 * 1.700, 0.01);
  EXPECT_NEAR(rig.CellLoad()[5], 2.0 * p.r_m_m * rig.propeller_thrust_N(), 1e-12);
  // Free stream lowers the thrust (fig. 2E): spin the platform.
  const double static_thrust = rig.propeller_thrust_N();
  rig.CommandTurntable(40.0);  // v_s = 9.9 m/s
  rig.AdvanceTo(6'000'000);
  EXPECT_LT(rig.propeller_thrust_N(), 0.8 * static_thrust);
  EXPECT_NEAR(rig.CellLoad()[5],
              2.0 * p.r_m_m * rig.propeller_thrust_N() - p.k_d_N_m_s2 * std::pow(rig.turntable().rate_rad_per_s, 2),
              1e-12);
}

TEST(SimRig, CurrentLimitPutsTheSupplyInConstantCurrent) {
  SimParams p = PropParams();
  auto rig_or = SimRig::Create(p, 0);
  ASSERT_TRUE(rig_or.ok());
  SimRig& rig = **rig_or;
  rig.SetSupplyVoltage(1, 2.75);
  rig.SetSupplyCurrentLimit(1, 2.0);
  rig.SetSupplyOutput(true);
  rig.AdvanceTo(2'000'000);
  EXPECT_NEAR(rig.OutputCurrent(1), 2.0, 1e-6);
  EXPECT_LT(rig.OutputVoltage(1), 2.75);
  rig.SetSupplyOutput(false);
  EXPECT_EQ(rig.OutputCurrent(1), 0.0);
  EXPECT_EQ(rig.OutputVoltage(1), 0.0);
}

TEST(SimDevices, PowerAndTachometerSeeTheMotors) {
  SimParams p = PropParams();
  auto rig_or = SimRig::Create(p, 0);
  ASSERT_TRUE(rig_or.ok());
  SimRig& rig = **rig_or;
  auto supply = CreateSimSupply(&rig, "supply", {}, "test");
  auto power = CreateSimPowerSensor(&rig, "power", {}, "test");
  auto tach = CreateSimTachometer(&rig, "tach", Settings({{"rate_Hz", 10}}), "test");
  ASSERT_TRUE(supply.ok() && power.ok() && tach.ok());
  for (drivers::LifecycleDevice* d : {static_cast<drivers::LifecycleDevice*>(supply->get()),
                                      static_cast<drivers::LifecycleDevice*>(power->get()),
                                      static_cast<drivers::LifecycleDevice*>(tach->get())}) {
    ASSERT_TRUE(d->Configure().ok());
    ASSERT_TRUE(d->Start().ok());
  }
  ASSERT_TRUE((*supply)->SetCurrentLimit(1, 3.2).ok());
  ASSERT_TRUE((*supply)->SetVoltage(1, 1.94).ok());
  EXPECT_EQ((*supply)->SetVoltage(1, 40.0).code(), StatusCode::kOutOfRange);  // device range
  EXPECT_EQ((*supply)->SetVoltage(3, 1.0).code(), StatusCode::kOutOfRange);
  ASSERT_TRUE((*supply)->SetOutput(true).ok());
  rig.AdvanceTo(1'000'000);
  std::vector<drivers::PowerSample> pw;
  std::vector<drivers::TachometerSample> tw;
  for (int64_t t = 11'000'000; t <= 61'000'000; t += 10'000'000) {
    rig.AdvanceTo(t);
    ASSERT_TRUE((*power)->Read(microseconds(0), &pw).ok());
    ASSERT_TRUE((*tach)->Read(microseconds(0), &tw).ok());
  }
  EXPECT_EQ(pw.size(), 30u * 61);
  EXPECT_EQ(tw.size(), 10u * 61);
  double i_mean = 0.0, w_mean = 0.0;
  for (size_t k = 30; k < pw.size(); ++k) i_mean += pw[k].current_A;
  i_mean /= static_cast<double>(pw.size() - 30);
  for (size_t k = 10; k < tw.size(); ++k) w_mean += tw[k].omega_rad_per_s;
  w_mean /= static_cast<double>(tw.size() - 10);
  EXPECT_NEAR(i_mean, 2 * 1.070, 0.01);     // PAPERLIKE: 1.070 A per motor at 1.94 V
  EXPECT_NEAR(w_mean, 1533.2, 5.0 * 25.0 / std::sqrt(600.0));
  auto st = (*supply)->ReadChannel(1);
  ASSERT_TRUE(st.ok());
  EXPECT_TRUE(st->output_on);
  EXPECT_NEAR(st->measured_current_A, 2.14, 0.01);
  ASSERT_TRUE((*supply)->Stop().ok());  // the safe state: output off
  EXPECT_FALSE(rig.output_on());
}

TEST(SimDevices, InjectedFaults) {
  SimParams p = WingParams();
  auto rig_or = SimRig::Create(p, 0);
  ASSERT_TRUE(rig_or.ok());
  SimRig& rig = **rig_or;
  auto ft = CreateSimForceTorqueSensor(
      &rig, "load_cell",
      Settings({{"rate_Hz", 100}, {"fault_nan_every", 10}, {"fault_dropout_every", 25}, {"fault_stop_after_reads", 3}}),
      "test");
  ASSERT_TRUE(ft.ok());
  std::vector<ForceTorqueSample> out;
  EXPECT_EQ((*ft)->Read(microseconds(0), &out).code(), StatusCode::kFailedPrecondition);
  ASSERT_TRUE((*ft)->Configure().ok() && (*ft)->Start().ok());
  rig.AdvanceTo(1'000'000);
  ASSERT_TRUE((*ft)->Read(microseconds(0), &out).ok());
  // 100 samples, every 25th lost: 96 delivered, with gaps in the sequence.
  ASSERT_EQ(out.size(), 96u);
  int nan = 0, gaps = 0;
  for (size_t i = 0; i < out.size(); ++i) {
    nan += std::isnan(out[i].force_N[0]) ? 1 : 0;
    if (i > 0 && out[i].sequence != out[i - 1].sequence + 1) ++gaps;
  }
  EXPECT_EQ(gaps, 3);
  EXPECT_EQ(nan, 8);  // 10, 20, .., 100 except 50 and 100 (dropped)
  EXPECT_EQ((*ft)->counters().dropped, 4u);
  out.clear();
  EXPECT_EQ((*ft)->Read(microseconds(0), &out).code(), StatusCode::kDeadlineExceeded);  // nothing due
  rig.AdvanceTo(2'000'000);
  EXPECT_TRUE((*ft)->Read(microseconds(0), &out).ok());  // read 3
  rig.AdvanceTo(3'000'000);
  EXPECT_EQ((*ft)->Read(microseconds(0), &out).code(), StatusCode::kDeadlineExceeded);  // stopped answering
  EXPECT_EQ((*ft)->counters().timeouts, 1u);

  auto tt = CreateSimTurntable(&rig, "turntable", Settings({{"fault_stop_after_reads", 2}}), "test");
  ASSERT_TRUE(tt.ok());
  ASSERT_TRUE((*tt)->Configure().ok() && (*tt)->Start().ok());
  EXPECT_EQ((*tt)->CommandRate(std::nan("")).code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE((*tt)->ReadState().ok());
  EXPECT_TRUE((*tt)->ReadState().ok());
  EXPECT_EQ((*tt)->ReadState().status().code(), StatusCode::kUnavailable);
}

TEST(SimDevices, RateAndSettingErrorsNameTheKey) {
  SimParams p = WingParams();
  auto rig = SimRig::Create(p, 0);
  ASSERT_TRUE(rig.ok());
  auto ft = CreateSimForceTorqueSensor(rig->get(), "load_cell", Settings({{"rate_Hz", 8000}}), "rig.toml");
  ASSERT_FALSE(ft.ok());
  EXPECT_EQ(ft.status().code(), StatusCode::kOutOfRange);
  EXPECT_NE(ft.status().message().find("devices.load_cell.rate_Hz"), std::string::npos) << ft.status().message();
}

TEST(SimRig, ShippedHilRigIsAtItsFlightCondition) {
  const std::string path = std::string(SAMARA_DATASETS_DIR) + "/rigs/sim_hil.toml";
  toml::table root = toml::parse_file(path);
  auto p = ParseSimParams(*root["sim"].as_table(), path);
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  auto rig_or = SimRig::Create(*p, 0);
  ASSERT_TRUE(rig_or.ok());
  SimRig& rig = **rig_or;
  rig.SetSupplyVoltage(1, 2.53);
  rig.SetSupplyCurrentLimit(1, 3.2);
  rig.SetSupplyOutput(true);
  rig.CommandTurntable(18.8);
  rig.AdvanceTo(10'000'000);
  const auto load = rig.CellLoad();
  const double prop_torque = 2.0 * p->r_m_m * rig.propeller_thrust_N();
  EXPECT_NEAR(load[2], 0.034 * 9.81, 0.02 * 0.333);     // carries a 34 g vehicle
  EXPECT_LT(std::abs(load[5]), 0.05 * prop_torque);     // yaw torque balanced
  EXPECT_LT(rig.OutputCurrent(1), 3.2);                 // under the supply limit
}

TEST(SimParams, ParsesAndRejectsWithPositions) {
  auto parse = [](const char* text) {
    toml::table root = toml::parse(std::string_view(text), std::string_view("rig.toml"));
    return ParseSimParams(*root["sim"].as_table(), "rig.toml");
  };
  auto ok = parse("[sim]\npayload = \"prop\"\nseed = 9\n[sim.propeller]\nr_m = 0.2\n");
  ASSERT_TRUE(ok.ok()) << ok.status().ToString();
  EXPECT_EQ(ok->payload, Payload::kProp);
  EXPECT_EQ(ok->seed, 9u);
  EXPECT_EQ(ok->r_m_m, 0.2);
  auto bad = parse("[sim]\npayload = \"prop\"\n[sim.propeller]\nr_mm = 0.2\n");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("rig.toml:4:8: sim.propeller.r_mm: unknown key"), std::string::npos)
      << bad.status().message();
  auto nowing = parse("[sim]\npayload = \"wing\"\n");
  EXPECT_EQ(nowing.status().code(), StatusCode::kNotFound);
  auto badtype = parse("[sim]\npayload = \"prop\"\n[sim.motor]\nk_m = \"x\"\n");
  ASSERT_FALSE(badtype.ok());
  EXPECT_NE(badtype.status().message().find("rig.toml:4:7: sim.motor.k_m: expected a number"), std::string::npos)
      << badtype.status().message();
}

}  // namespace
}  // namespace samara::sim
