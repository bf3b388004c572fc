// Each campaign kind's reduction on a synthetic run whose truth is known:
// the points must come back within the noise, with the drift removed.
#include "lib/reduction/kinds.h"

#include <gtest/gtest.h>

#include <cmath>

#include "test/lib/reduction/synthetic_run.h"

namespace samara::reduction {
namespace {

using testing::kNaN;
using testing::MakeRun;
using testing::Spec;
using testing::Step;
using testing::Truth;

RunWindows Windows(const Spec& spec) {
  auto made = MakeRun(spec);
  WindowOptions opt;
  auto r = ReduceWindows(made.series, EstimateStreamRates(made.series), opt);
  EXPECT_TRUE(r.ok()) << r.status().ToString();
  return r.ok() ? *r : RunWindows{};
}

// Standard error of a window mean of `n` samples of noise `sd`, with room
// for the bias line's own uncertainty (two rests of 100 samples).
double Tol(double sd, int n) { return 5.0 * sd * std::sqrt(1.0 / n + 2.0 / 100.0); }

TEST(KindsTest, WingThrustFromTheHorizontalTorqueOverTheArmAndDragTorqueFromTz) {
  constexpr double kCt = 2.5e-4, kCq = 2.0e-5, kArm = 0.2;
  Spec spec;
  spec.steps = {{2 * M_PI}, {6 * M_PI}, {14 * M_PI}};
  spec.bias0 = {0, 0, 0, 0.01, -0.004, 0.002};
  spec.bias_drift_per_s = {0, 0, 0, 2e-4, 3e-4, -1e-4};
  spec.torque_noise_Nm = 1e-4;
  spec.rate_noise = 2e-3;
  // The cell reads thrust as −T·arm on Ty and the drag torque as −Q on Tz.
  spec.truth = [&](const Step& s) {
    Truth t;
    const double w2 = s.rate_rad_per_s * s.rate_rad_per_s;
    t.wrench[kTy] = -kCt * w2 * kArm;
    t.wrench[kTz] = -kCq * w2;
    return t;
  };
  RunWindows w = Windows(spec);
  LoadCellGeometry g{kTy, -1.0, kArm, -1.0};
  auto r = ReduceWing(w, g);
  ASSERT_EQ(r.points.size(), 3u);
  EXPECT_TRUE(r.skipped.empty());
  for (size_t k = 0; k < 3; ++k) {
    const WingPoint& p = r.points[k];
    const double omega = spec.steps[k].rate_rad_per_s;
    EXPECT_NEAR(p.omega_rad_per_s.mean, omega, 1e-3);
    EXPECT_NEAR(p.thrust_N.mean, kCt * omega * omega, Tol(spec.torque_noise_Nm, 400) / kArm);
    EXPECT_NEAR(p.torque_Nm.mean, kCq * omega * omega, Tol(spec.torque_noise_Nm, 400));
    EXPECT_NEAR(p.thrust_N.sd, spec.torque_noise_Nm / kArm, 0.15 * spec.torque_noise_Nm / kArm);
    EXPECT_EQ(p.thrust_N.n, 400);
    EXPECT_FALSE(p.outlier);
  }
}

TEST(KindsTest, TareTorqueAgainstOmegaGivesThePlatformDrag) {
  constexpr double kKd = 1.0e-5;
  Spec spec;
  spec.kind = "tare";
  spec.steps = {{10}, {15}, {20}, {25}, {30}, {35}, {40}};
  spec.bias_drift_per_s = {0, 0, 0, 0, 0, 2e-5};
  spec.torque_noise_Nm = 1e-4;
  spec.truth = [&](const Step& s) {
    Truth t;
    t.wrench[kTz] = -kKd * s.rate_rad_per_s * s.rate_rad_per_s;
    return t;
  };
  RunWindows w = Windows(spec);
  auto r = ReduceTare(w, LoadCellGeometry{});
  ASSERT_EQ(r.points.size(), 7u);
  double num = 0, den = 0;
  for (size_t k = 0; k < 7; ++k) {
    const double omega = spec.steps[k].rate_rad_per_s;
    EXPECT_NEAR(r.points[k].torque_Nm.mean, -kKd * omega * omega, Tol(spec.torque_noise_Nm, 400));
    num += r.points[k].torque_Nm.mean * omega * omega;
    den += std::pow(omega, 4);
  }
  EXPECT_NEAR(-num / den, kKd, 0.01 * kKd);  // least squares through the origin
  EXPECT_TRUE(ReduceWing(w, LoadCellGeometry{}).points.size() ==
              7u);  // other kinds still reduce if asked
}

// u = i R + k ω at every step (docs/models.md §4), the motor loaded by a
// propeller: i = k_q ω² / k_m.
TEST(KindsTest, MotorSweepFromThePowerSensorAndTheTachometer) {
  constexpr double kKm = 6.58e-4, kRm = 0.87, kKq = 2.3e-10;
  Spec spec;
  spec.kind = "motor";
  spec.steps = {{0, 0.5}, {0, 1.0}, {0, 1.5}, {0, 2.0}, {0, 2.5}, {0, 3.0}};
  spec.with_power = spec.with_supply = spec.with_tach = true;
  spec.measure_s = 10.0;
  spec.power_noise = 0.005;
  spec.tach_noise = 25.0;
  spec.truth = [&](const Step& s) {
    // ω from the torque balance k_m (u − k_m ω)/R = k_q ω².
    const double a = kKq * kRm / kKm, b = kKm, c = -s.voltage_V;
    Truth t;
    t.rotor_rad_per_s = (-b + std::sqrt(b * b - 4 * a * c)) / (2 * a);
    t.voltage_V = s.voltage_V;
    t.current_A = (s.voltage_V - kKm * t.rotor_rad_per_s) / kRm;
    return t;
  };
  RunWindows w = Windows(spec);
  auto r = ReduceMotor(w);
  ASSERT_EQ(r.points.size(), 6u) << (r.skipped.empty() ? "" : r.skipped[0].reason);
  // ω = a u + b i, least squares: a = 1/k_m, b = −R_m/k_m.
  double suu = 0, sui = 0, sii = 0, suw = 0, siw = 0;
  for (size_t k = 0; k < 6; ++k) {
    const MotorPoint& p = r.points[k];
    const Truth t = spec.truth(spec.steps[k]);
    EXPECT_EQ(p.source, ElectricalSource::kPowerSensor);
    EXPECT_NEAR(p.u_m_V.mean, t.voltage_V, 5 * 0.005 / std::sqrt(300.0));
    EXPECT_NEAR(p.current_A.mean, t.current_A, 5 * 0.005 / std::sqrt(300.0));
    EXPECT_NEAR(p.omega_rad_per_s.mean, t.rotor_rad_per_s, 5 * 25.0 / std::sqrt(20.0));
    EXPECT_EQ(p.omega_rad_per_s.n, 20);  // 10 s at 2 Hz
    const double u = p.u_m_V.mean, i = p.current_A.mean, om = p.omega_rad_per_s.mean;
    suu += u * u, sui += u * i, sii += i * i, suw += u * om, siw += i * om;
  }
  const double det = suu * sii - sui * sui;
  const double a = (suw * sii - siw * sui) / det, b = (siw * suu - suw * sui) / det;
  EXPECT_NEAR(1.0 / a, kKm, 0.05 * kKm);
  EXPECT_NEAR(-b / a, kRm, 0.1 * kRm);
  // Primary stream: the tachometer, 20 planned per window.
  EXPECT_EQ(w.windows[0].primary, PrimaryStream::kTach);
  EXPECT_EQ(w.windows[0].planned_samples, 20);
  EXPECT_TRUE(w.windows[0].complete);

  // Without the power sensor: the supply's own readings; without either, no point.
  spec.with_power = false;
  auto supply = ReduceMotor(Windows(spec));
  ASSERT_EQ(supply.points.size(), 6u);
  EXPECT_EQ(supply.points[0].source, ElectricalSource::kSupply);
  spec.with_supply = false;
  auto none = ReduceMotor(Windows(spec));
  EXPECT_TRUE(none.points.empty());
  ASSERT_EQ(none.skipped.size(), 6u);
  EXPECT_NE(none.skipped[0].reason.find("needs the current"), std::string::npos);
  spec.with_tach = false;
  spec.with_power = true;
  auto no_tach = ReduceMotor(Windows(spec));
  EXPECT_TRUE(no_tach.points.empty());
  EXPECT_NE(no_tach.skipped[0].reason.find("tachometer"), std::string::npos)
      << no_tach.skipped[0].reason;
}

// A prop run as sim_prop.toml schedules it: tare spins with the supply off,
// static thrust, then free stream; τ_z = 2 r_m t_p − k_d Ω².
TEST(KindsTest, PropThrustFromTheVerticalTorqueWithThePlatformDragRemoved) {
  constexpr double kRm = 0.247, kKd = 1.0e-5;
  auto thrust = [](double u, double v_s) { return 0.04 * u - 0.003 * v_s; };
  Spec spec;
  spec.kind = "prop";
  spec.steps = {{10, kNaN}, {20, kNaN}, {30, kNaN}, {0, 1.0},
                {0, 2.0},   {10, 1.94}, {20, 1.94}, {40, 1.94}};
  spec.with_power = spec.with_tach = true;
  spec.torque_noise_Nm = 1e-4;
  spec.power_noise = 0.005;
  spec.rate_noise = 0.002;  // the encoder's noise: its mean at rest is a hair either side of 0
  spec.bias_drift_per_s = {0, 0, 0, 0, 0, 1e-5};
  spec.truth = [&](const Step& s) {
    Truth t;
    const double omega = s.rate_rad_per_s;
    const bool powered = std::isfinite(s.voltage_V);
    const double tp = powered ? thrust(s.voltage_V, omega * kRm) : 0.0;
    t.wrench[kTz] = 2 * kRm * tp - kKd * omega * omega;
    t.voltage_V = powered ? s.voltage_V : 0.0;
    t.current_A = powered ? 1.5 * s.voltage_V : 0.0;
    t.rotor_rad_per_s = powered ? 1000.0 * s.voltage_V : 0.0;
    return t;
  };
  RunWindows w = Windows(spec);
  auto tare = ReduceTare(w, LoadCellGeometry{});
  ASSERT_EQ(tare.points.size(), 3u);  // the supply-off spins only
  auto prop = ReduceProp(w, LoadCellGeometry{}, {kRm, kKd});
  ASSERT_TRUE(prop.ok()) << prop.status().ToString();
  ASSERT_EQ(prop->points.size(), 5u);
  for (size_t k = 0; k < 5; ++k) {
    const PropPoint& p = prop->points[k];
    const Step& s = spec.steps[k + 3];
    EXPECT_EQ(w.windows[p.window].marker.step, static_cast<int>(k + 3));
    if (s.rate_rad_per_s == 0.0) {
      EXPECT_EQ(p.v_s_m_per_s, 0.0);  // at rest, never −1e-5 m/s of noise
    } else {
      EXPECT_NEAR(p.v_s_m_per_s, s.rate_rad_per_s * kRm, 1e-4);
    }
    EXPECT_NEAR(p.thrust_N.mean, thrust(s.voltage_V, s.rate_rad_per_s * kRm),
                Tol(1e-4, 400) / (2 * kRm));
    EXPECT_NEAR(p.u_m_V.mean, s.voltage_V, 0.005);
    EXPECT_NEAR(p.omega_rad_per_s.mean, 1000.0 * s.voltage_V, 1e-6);
    EXPECT_EQ(p.source, ElectricalSource::kPowerSensor);
  }
  // Leaving k_d out biases the free-stream points by k_d Ω² / (2 r_m).
  auto no_kd = ReduceProp(w, LoadCellGeometry{}, {kRm, 0.0});
  ASSERT_TRUE(no_kd.ok());
  EXPECT_NEAR(prop->points[4].thrust_N.mean - no_kd->points[4].thrust_N.mean,
              kKd * 1600 / (2 * kRm), 1e-6);
  EXPECT_EQ(ReduceProp(w, LoadCellGeometry{}, {0.0, kKd}).status().code(), StatusCode::kOutOfRange);
  EXPECT_EQ(ReduceProp(w, LoadCellGeometry{}, {kRm, kNaN}).status().code(),
            StatusCode::kOutOfRange);
}

TEST(KindsTest, HilTrialsMeanPowerAndTheFlightCondition) {
  Spec spec;
  spec.kind = "hil";
  spec.steps = {{18.8, 2.53}};
  spec.repeats = 3;
  spec.measure_s = 30.0;
  spec.with_power = true;
  spec.power_noise = 0.01;
  spec.force_noise_N = 0.0025;
  spec.torque_noise_Nm = 1e-4;
  spec.truth = [](const Step& s) {
    Truth t;
    t.wrench[kFz] = 0.333;
    t.wrench[kTz] = 0.0004;
    t.voltage_V = s.voltage_V;
    t.current_A = 3.1;
    return t;
  };
  RunWindows w = Windows(spec);
  EXPECT_EQ(w.windows[0].primary, PrimaryStream::kPower);
  EXPECT_EQ(w.windows[0].planned_samples, 900);
  auto r = ReduceHil(w, LoadCellGeometry{});
  ASSERT_EQ(r.points.size(), 3u);
  for (const HilTrial& t : r.points) {
    EXPECT_NEAR(t.power_W.mean, 2.53 * 3.1, 5 * 0.035 / std::sqrt(900.0));
    EXPECT_NEAR(t.voltage_V.mean, 2.53, 0.002);
    EXPECT_NEAR(t.vertical_force_N.mean, 0.333, Tol(0.0025, 6000));
    EXPECT_NEAR(t.yaw_torque_Nm.mean, 0.0004, Tol(1e-4, 6000));
    EXPECT_NEAR(t.duration_s, 30.0, 1e-6);
    EXPECT_NEAR(t.rate_rad_per_s.mean, 18.8, 1e-9);
    EXPECT_FALSE(t.outlier);
  }
}

TEST(KindsTest, ARepeatFarFromTheOthersIsFlaggedAsAnOutlier) {
  Spec spec;
  spec.steps = {{10}, {20}};
  spec.repeats = 4;
  spec.torque_noise_Nm = 1e-4;
  spec.truth = [](const Step& s) {
    Truth t;
    t.wrench[kTx] = 3e-5 * s.rate_rad_per_s * s.rate_rad_per_s;
    return t;
  };
  auto made = MakeRun(spec);
  // The third repeat of 20 rad/s (step 5) is knocked: +2 mN·m on Tx for its whole window.
  const int64_t t0 =
      testing::kT0 + static_cast<int64_t>(made.measure_start_s[5] * testing::kSecond);
  for (auto& s : made.series.wrench) {
    if (s.utime >= t0 && s.utime < t0 + 2 * testing::kSecond) s.wrench[kTx] += 0.002;
  }
  auto w = ReduceWindows(made.series, EstimateStreamRates(made.series));
  ASSERT_TRUE(w.ok());
  auto r = ReduceWing(*w, LoadCellGeometry{});
  ASSERT_EQ(r.points.size(), 8u);
  for (size_t k = 0; k < 8; ++k) {
    EXPECT_EQ(r.points[k].outlier, k == 5) << k << ": " << r.points[k].outlier_note;
  }
  EXPECT_NE(r.points[5].outlier_note.find("median"), std::string::npos);
}

TEST(KindsTest, OutlierRuleNeedsThreeRepeatsAndScalesWithTheirSpread) {
  std::vector<RepeatValue> v = {{"a", 1.000, 0.001}, {"a", 1.001, 0.001}, {"a", 0.999, 0.001},
                                {"a", 1.200, 0.001}, {"b", 5.0, 0.01},    {"b", 9.0, 0.01},
                                {"c", 2.00, 0.001},  {"c", 2.05, 0.001},  {"c", 1.95, 0.001},
                                {"c", 2.10, 0.001}};
  auto f = FlagRepeatOutliers(v);
  EXPECT_TRUE(f[3].outlier);
  for (int i : {0, 1, 2, 4, 5, 6, 7, 8, 9}) EXPECT_FALSE(f[i].outlier) << i;
}

TEST(KindsTest, WindowsWithoutTheTurntableGiveNoWingPoint) {
  Spec spec;
  spec.steps = {{10}};
  spec.torque_noise_Nm = 1e-4;
  auto made = MakeRun(spec);
  made.series.rate.clear();
  auto w = ReduceWindows(made.series, EstimateStreamRates(made.series));
  ASSERT_TRUE(w.ok());
  auto r = ReduceWing(*w, LoadCellGeometry{});
  EXPECT_TRUE(r.points.empty());
  ASSERT_EQ(r.skipped.size(), 1u);
  EXPECT_NE(r.skipped[0].reason.find("0 turntable samples"), std::string::npos)
      << r.skipped[0].reason;
}

}  // namespace
}  // namespace samara::reduction
