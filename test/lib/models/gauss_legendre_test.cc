#include "lib/models/gauss_legendre.h"

#include <cmath>

#include <gtest/gtest.h>

namespace samara::models {
namespace {

TEST(GaussLegendreTest, FivePointRuleMatchesClosedForm) {
  const QuadratureRule q = GaussLegendre(5);
  const double a = std::sqrt(5.0 - 2.0 * std::sqrt(10.0 / 7.0)) / 3.0;
  const double b = std::sqrt(5.0 + 2.0 * std::sqrt(10.0 / 7.0)) / 3.0;
  EXPECT_NEAR(q.nodes[0], -b, 1e-15);
  EXPECT_NEAR(q.nodes[1], -a, 1e-15);
  EXPECT_NEAR(q.nodes[2], 0.0, 1e-15);
  EXPECT_NEAR(q.nodes[3], a, 1e-15);
  EXPECT_NEAR(q.weights[0], (322.0 - 13.0 * std::sqrt(70.0)) / 900.0, 1e-15);
  EXPECT_NEAR(q.weights[2], 128.0 / 225.0, 1e-15);
}

TEST(GaussLegendreTest, ExactForPolynomialsUpToDegree2nMinus1) {
  for (int n : {1, 2, 3, 5, 7}) {
    const QuadratureRule q = GaussLegendre(n);
    for (int degree = 0; degree <= 2 * n - 1; ++degree) {
      double sum = 0.0;
      for (int k = 0; k < n; ++k) sum += q.weights[k] * std::pow(q.nodes[k], degree);
      const double exact = degree % 2 == 1 ? 0.0 : 2.0 / (degree + 1.0);
      EXPECT_NEAR(sum, exact, 1e-13) << "n = " << n << ", degree " << degree;
    }
    // Degree 2n is not integrated exactly: the rule is not trivially right.
    double sum = 0.0;
    for (int k = 0; k < n; ++k) sum += q.weights[k] * std::pow(q.nodes[k], 2 * n);
    EXPECT_GT(std::abs(sum - 2.0 / (2 * n + 1.0)), 1e-12) << "n = " << n;
  }
}

TEST(GaussLegendreTest, LargeRulesIntegrateSmoothFunctions) {
  for (int n : {16, 40, 64}) {
    const QuadratureRule q = GaussLegendre(n);
    double sum = 0.0, wsum = 0.0;
    for (int k = 0; k < n; ++k) sum += q.weights[k] * std::exp(q.nodes[k]), wsum += q.weights[k];
    EXPECT_NEAR(sum, std::exp(1.0) - std::exp(-1.0), 1e-13) << n;
    EXPECT_NEAR(wsum, 2.0, 1e-13) << n;
  }
}

TEST(GaussLegendreTest, NodesAscendingInsideInterval) {
  const QuadratureRule q = GaussLegendre(33);
  for (size_t k = 1; k < q.nodes.size(); ++k) EXPECT_LT(q.nodes[k - 1], q.nodes[k]);
  EXPECT_GT(q.nodes.front(), -1.0);
  EXPECT_LT(q.nodes.back(), 1.0);
}

}  // namespace
}  // namespace samara::models
