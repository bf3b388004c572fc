// The reported standard errors mean what they say (issue 8 §1): over fresh
// simulated truths per family (test/lib/sysid/coverage.h; trial k uses seed
// 1000 + k), the estimates fall within 1 reported SE of their truth in
// 68 ± 10 % of cases and within 2 SE in at least 90 %, pooled over the
// family's parameters; and no single parameter is miscalibrated: the RMS
// of (estimate − truth)/SE of each lies within `tolerance` of 1 (its value
// when calibrated; its sampling SD is ~1/sqrt(2 n)). The wing's pooled
// covariance of before (C_L0 RMS z 1.38, C_D0 0.72 over 200 truths) fails
// that, and the test says so (README, "Standard errors").
// test/benchmarks/sysid/sysid_coverage prints the same tables.
#include "test/lib/sysid/coverage.h"

#include <algorithm>
#include <cmath>
#include <functional>

#include <fmt/format.h>
#include <gtest/gtest.h>

namespace samara::sysid::coverage {
namespace {

#ifdef SAMARA_SANITIZE_BUILD
// The sanitizer build runs ~20× slower: fewer truths of the wing, whose
// fits cost the most.
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif

struct Sample {
  int truths;
  double tolerance;  // on each parameter's RMS z
};
const Sample kWing = kSanitized ? Sample{60, 0.4} : Sample{200, 0.25};
const Sample kPropeller{60, 0.4};
const Sample kLinear{400, 0.25};

std::string TableOf(const Coverage& c) {
  std::string table;
  for (const CoverageRow& r : c.rows) {
    table += fmt::format("  {:8} n {:4}  1 SE {:5.1f} %  2 SE {:5.1f} %  RMS z {:.2f}  mean z {:+.2f}\n",
                         r.parameter, r.n, 100 * r.within_1se, 100 * r.within_2se, r.rms_z, r.mean_z);
  }
  return table;
}

Coverage RunTrials(const std::function<Trial(std::uint64_t)>& run, int truths) {
  std::vector<Trial> trials;
  for (int k = 0; k < truths; ++k) trials.push_back(run(1000 + k));
  return Tally(trials);
}

void ExpectCalibrated(const std::function<Trial(std::uint64_t)>& run, const Sample& sample) {
  const Coverage c = RunTrials(run, sample.truths);
  EXPECT_EQ(c.refused, 0) << (c.failures.empty() ? "" : c.failures.front());
  const std::string table = TableOf(c);
  const CoverageRow& all = c.rows.back();
  ASSERT_EQ(all.parameter, "all");
  EXPECT_GE(all.within_1se, 0.58) << table;
  EXPECT_LE(all.within_1se, 0.78) << table;
  EXPECT_GE(all.within_2se, 0.90) << table;
  for (const CoverageRow& r : c.rows) {
    EXPECT_NEAR(r.rms_z, 1.0, sample.tolerance) << r.parameter << "\n" << table;
  }
  std::printf("%s", table.c_str());
}

// Random lift/drag sets, six random wings, the 29 configurations, the
// example dataset's per-point noise, through the ctcq fit (with its SEs).
TEST(CoverageTest, WingLiftDragSet) {
  ExpectCalibrated([](std::uint64_t s) { return WingTrial(s); }, kWing);
}

// The same without the ctcq SEs (a coeffs file that lacks the columns).
TEST(CoverageTest, WingLiftDragSetWithoutCtcqStandardErrors) {
  WingTrialOptions options;
  options.use_ctcq_se = false;
  ExpectCalibrated([&](std::uint64_t s) { return WingTrial(s, options); }, kWing);
}

// The check has teeth: the pooled covariance (one residual variance for
// both series, the covariance of before) fails it on the same truths.
TEST(CoverageTest, PooledWingCovarianceIsMiscalibrated) {
  WingTrialOptions options;
  options.use_ctcq_se = false;
  options.fit.covariance = LiftDragCovariance::kPooled;
  const Coverage c = RunTrials([&](std::uint64_t s) { return WingTrial(s, options); }, kWing.truths);
  double worst = 0.0;
  for (const CoverageRow& r : c.rows) worst = std::max(worst, std::abs(r.rms_z - 1.0));
  EXPECT_GT(worst, kWing.tolerance) << TableOf(c);
}

TEST(CoverageTest, Motor) {
  ExpectCalibrated([](std::uint64_t s) { return MotorTrial(s); }, kLinear);
}

TEST(CoverageTest, Tare) {
  ExpectCalibrated([](std::uint64_t s) { return TareTrial(s); }, kLinear);
}

TEST(CoverageTest, PropellerWithMotorThrustOnly) {
  ExpectCalibrated([](std::uint64_t s) { return PropMotorTrial(s, false); }, kPropeller);
}

TEST(CoverageTest, PropellerWithMotorThrustAndOmega) {
  ExpectCalibrated([](std::uint64_t s) { return PropMotorTrial(s, true); }, kPropeller);
}

TEST(CoverageTest, PropellerFromMeasuredSpeedThrustAndTorque) {
  ExpectCalibrated([](std::uint64_t s) { return PropDatabaseTrial(s, true); }, kPropeller);
}

TEST(CoverageTest, PropellerFromMeasuredSpeedThrustOnly) {
  ExpectCalibrated([](std::uint64_t s) { return PropDatabaseTrial(s, false); }, kPropeller);
}

}  // namespace
}  // namespace samara::sysid::coverage
