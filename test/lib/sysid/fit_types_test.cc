#include "lib/sysid/fit_types.h"

#include <cmath>

#include <Eigen/Dense>
#include <gtest/gtest.h>

namespace samara::sysid {
namespace {

Identification Named(std::vector<std::string> names) {
  Identification id;
  id.parameters = std::move(names);
  return id;
}

// Two exactly proportional columns and an independent one: rank 2, the
// proportional pair (and only it) not identifiable, the condition number
// infinite or astronomically large.
TEST(FitTypesTest, AnalyzeJacobianFindsTheNullSpaceParameters) {
  Eigen::MatrixXd j(5, 3);
  for (int i = 0; i < 5; ++i) {
    const double x = 1.0 + i;
    j(i, 0) = x * x;
    j(i, 1) = -3e4 * x * x;  // a different scale, the same direction
    j(i, 2) = std::sin(x);
  }
  Identification id = Named({"a", "b", "c"});
  AnalyzeJacobian(j, &id);
  EXPECT_EQ(id.rank, 2);
  EXPECT_EQ(id.not_identifiable, (std::vector<std::string>{"a", "b"}));
  EXPECT_GT(id.condition_number, 1e12);
  ASSERT_EQ(id.singular_values.size(), 3u);
  EXPECT_GE(id.singular_values[0], id.singular_values[1]);
  SetReason(&id);
  EXPECT_FALSE(id.identified());
  EXPECT_NE(id.reason.find("singular covariance (rank 2 of 3): the data do not determine a, b"),
            std::string::npos)
      << id.reason;
}

// Nearly collinear (correlation 1 − 1e-14): full numerical rank in double,
// but below kRankTolerance — an ill-conditioned covariance, not identified.
TEST(FitTypesTest, IllConditionedJacobianIsNotIdentified) {
  Eigen::MatrixXd j(4, 2);
  j << 1, 1, 2, 2, 3, 3 + 1e-7, 4, 4;
  Identification id = Named({"p", "q"});
  AnalyzeJacobian(j, &id);
  EXPECT_EQ(id.rank, 1);
  EXPECT_GT(id.condition_number, 1.0 / kRankTolerance);
  EXPECT_LT(id.condition_number, 1e12);
  SetReason(&id);
  EXPECT_NE(id.reason.find("ill-conditioned covariance"), std::string::npos) << id.reason;
  // A moderately correlated pair is fine.
  Eigen::MatrixXd good(4, 2);
  good << 1, 1.2, 2, 1.9, 3, 3.3, 4, 3.8;
  Identification ok = Named({"p", "q"});
  AnalyzeJacobian(good, &ok);
  SetReason(&ok);
  EXPECT_TRUE(ok.identified()) << ok.reason;
  EXPECT_EQ(ok.rank, 2);
  EXPECT_TRUE(ok.not_identifiable.empty());
}

// With uniform variance s² the sandwich is the Gauss–Newton s² (JᵀJ)⁻¹,
// the leverages sum to the rank, and the pseudo-inverse is the inverse.
TEST(FitTypesTest, SandwichReducesToGaussNewtonForEqualVariances) {
  Eigen::MatrixXd j(6, 2);
  j << 1, 0.5, 2, 0.1, 3, -0.4, 4, 0.9, 5, 0.3, 6, -1.2;
  const Eigen::Matrix2d gn = 0.25 * (j.transpose() * j).inverse();
  const Eigen::MatrixXd sandwich = SandwichCovariance(j, Eigen::VectorXd::Constant(6, 0.25));
  EXPECT_TRUE(sandwich.isApprox(gn, 1e-12)) << sandwich << "\n" << gn;
  EXPECT_TRUE(NormalMatrixPseudoInverse(j).isApprox((j.transpose() * j).inverse(), 1e-12));
  EXPECT_NEAR(Leverages(j).sum(), 2.0, 1e-12);
  // Unequal variances: the textbook (JᵀJ)⁻¹ Jᵀ Ω J (JᵀJ)⁻¹.
  Eigen::VectorXd omega(6);
  omega << 1, 2, 3, 4, 5, 6;
  const Eigen::Matrix2d bread = (j.transpose() * j).inverse();
  const Eigen::Matrix2d expected = bread * j.transpose() * omega.asDiagonal() * j * bread;
  EXPECT_TRUE(SandwichCovariance(j, omega).isApprox(expected, 1e-12));
}

TEST(FitTypesTest, BoundsAndStandardErrors) {
  Identification id = Named({"x", "y", "z"});
  CheckBounds({1.5, 0.3, 0.0}, {-1.0, 0.0, 0.0}, {1.5, 1.0, 2.0}, &id);
  EXPECT_EQ(id.at_bounds, (std::vector<std::string>{"x", "z"}));
  ASSERT_EQ(id.bound_text.size(), 2u);
  EXPECT_EQ(id.bound_text[0], "x = 1.5 (upper bound 1.5)");
  EXPECT_EQ(id.bound_text[1], "z = 0 (lower bound 0)");
  // Within the tolerance of a bound counts as on it; just inside does not.
  Identification near = Named({"x"});
  CheckBounds({1.5 - 1e-7}, {-1.0}, {1.5}, &near);
  EXPECT_EQ(near.at_bounds.size(), 1u);
  Identification inside = Named({"x"});
  CheckBounds({1.49}, {-1.0}, {1.5}, &inside);
  EXPECT_TRUE(inside.at_bounds.empty());

  id.rank = 3;
  Eigen::Matrix3d cov;
  cov << 4, 1, 0, 1, 9, 0, 0, 0, 1;
  const std::vector<double> se = StandardErrors(cov, &id);
  EXPECT_TRUE(std::isnan(se[0]));  // on its bound: no SE
  EXPECT_DOUBLE_EQ(se[1], 3.0);
  EXPECT_TRUE(std::isnan(se[2]));
  EXPECT_DOUBLE_EQ(id.correlation(1, 1), 1.0);
  EXPECT_DOUBLE_EQ(id.correlation(0, 1), 0.0);
  SetReason(&id);
  EXPECT_EQ(id.reason, "parameters x, z on their bounds: x = 1.5 (upper bound 1.5), z = 0 (lower bound 0)");
}

TEST(FitTypesTest, RangeOfSkipsNonFiniteValues) {
  const QuantityRange r = RangeOf("u_m", "V", {2.0, NAN, 0.5, 3.0, INFINITY});
  EXPECT_EQ(r.quantity, "u_m");
  EXPECT_EQ(r.unit, "V");
  EXPECT_DOUBLE_EQ(r.min, 0.5);
  EXPECT_DOUBLE_EQ(r.max, 3.0);
}

}  // namespace
}  // namespace samara::sysid
