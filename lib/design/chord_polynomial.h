// The design's chord polynomial c(r) = Σ γ_i r^i on [r_root, r_tip]
// (docs/models.md §8, degree 6) and the Bernstein form the optimizer works in.
//
// The monomial coefficients are the paper's parameters, but they are badly
// scaled for a search (γ_6 multiplies r⁶ ≈ 7e-4 at r = 0.3 m): the
// optimizer moves the Bernstein coefficients b_i of the same polynomial on
// the span, c = Σ b_i C(n,i) t^i (1 − t)^(n−i) with t = (r − r_root)/span.
// They are chords in metres, and b_i ≥ 0 for all i is a sufficient condition
// for c(r) ≥ 0 on the span (the curve lies in the hull of its coefficients).
#pragma once

#include <vector>

namespace samara::design {

/// Degree of the chord polynomial: seven coefficients γ_0..γ_6.
inline constexpr int kChordDegree = 6;

/// Monomial coefficients γ_0..γ_n of the polynomial whose Bernstein
/// coefficients on [r_root, r_tip] are `bernstein` (n + 1 of them).
std::vector<double> BernsteinToMonomial(const std::vector<double>& bernstein, double r_root_m,
                                        double r_tip_m);

/// The inverse of BernsteinToMonomial (same degree).
std::vector<double> MonomialToBernstein(const std::vector<double>& gamma, double r_root_m,
                                        double r_tip_m);

/// Σ gamma[i] r^i (Horner).
double EvaluatePolynomial(const std::vector<double>& gamma, double r);

/// The smallest and largest value of a polynomial on [a, b] and where they
/// occur, exact to ~1e-12 relative in r: the extremes are at the ends or at
/// roots of the derivative, which are bracketed on a fine grid and refined.
struct PolynomialRange {
  double min = 0.0;
  double argmin = 0.0;
  double max = 0.0;
  double argmax = 0.0;
};
PolynomialRange PolynomialRangeOn(const std::vector<double>& gamma, double a, double b);

}  // namespace samara::design
