#include "lib/design/chord_polynomial.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace samara::design {
namespace {

// Random Bernstein coefficients on random spans (fixed seed 7): the
// monomial form evaluates to the same polynomial, and back.
TEST(ChordPolynomialTest, BernsteinAndMonomialAreTheSamePolynomial) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    const double a = 0.02 + 0.1 * u(rng), b = a + 0.05 + 0.2 * u(rng);
    std::vector<double> bern(7);
    for (double& v : bern) v = 0.1 * u(rng);
    const std::vector<double> gamma = BernsteinToMonomial(bern, a, b);
    ASSERT_EQ(gamma.size(), 7u);
    for (int k = 0; k <= 20; ++k) {
      const double t = k / 20.0, r = a + (b - a) * t;
      double direct = 0.0;
      for (int i = 0; i <= 6; ++i) {
        const double binom = std::tgamma(7) / (std::tgamma(i + 1) * std::tgamma(7 - i));
        direct += bern[i] * binom * std::pow(t, i) * std::pow(1 - t, 6 - i);
      }
      EXPECT_NEAR(EvaluatePolynomial(gamma, r), direct, 1e-11);  // m: rounding in the monomial form
    }
    const std::vector<double> back = MonomialToBernstein(gamma, a, b);
    for (int i = 0; i <= 6; ++i) EXPECT_NEAR(back[i], bern[i], 1e-9);
    // End values are the end coefficients.
    EXPECT_NEAR(EvaluatePolynomial(gamma, a), bern[0], 1e-11);
    EXPECT_NEAR(EvaluatePolynomial(gamma, b), bern[6], 1e-11);
  }
}

TEST(ChordPolynomialTest, RangeIsExactAgainstADenseScan) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<double> bern(7);
    for (double& v : bern) v = 0.05 + 0.05 * u(rng);
    const std::vector<double> g = BernsteinToMonomial(bern, 0.05, 0.3);
    const PolynomialRange r = PolynomialRangeOn(g, 0.05, 0.3);
    double lo = 1e9, hi = -1e9;
    for (int k = 0; k <= 200000; ++k) {
      const double v = EvaluatePolynomial(g, 0.05 + 0.25 * k / 200000.0);
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    // The scan can only miss an extreme by a little, never exceed it.
    EXPECT_GE(r.max, hi - 1e-15);
    EXPECT_LE(r.max, hi + 1e-10);
    EXPECT_LE(r.min, lo + 1e-15);
    EXPECT_GE(r.min, lo - 1e-10);
    EXPECT_NEAR(EvaluatePolynomial(g, r.argmax), r.max, 1e-15);
  }
  // A parabola's vertex inside, by hand: c = 0.1 − (r − 0.2)², max 0.1 at 0.2.
  const PolynomialRange p = PolynomialRangeOn({0.1 - 0.04, 0.4, -1.0}, 0.0, 0.3);
  EXPECT_NEAR(p.max, 0.1, 1e-15);
  EXPECT_NEAR(p.argmax, 0.2, 1e-9);
  EXPECT_NEAR(p.min, 0.06, 1e-15);
  EXPECT_EQ(p.argmin, 0.0);
}

TEST(ChordPolynomialTest, NonNegativeBernsteinMeansNonNegativeChord) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 100; ++trial) {
    std::vector<double> bern(7);
    for (double& v : bern) v = u(rng) < 0.3 ? 1e-6 : 0.08 * u(rng);
    const std::vector<double> g = BernsteinToMonomial(bern, 0.07, 0.3);
    EXPECT_GE(PolynomialRangeOn(g, 0.07, 0.3).min, 0.0);
  }
}

}  // namespace
}  // namespace samara::design
