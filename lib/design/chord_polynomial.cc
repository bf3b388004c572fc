#include "lib/design/chord_polynomial.h"

#include <algorithm>
#include <cmath>

#include "lib/models/root_finding.h"

namespace samara::design {
namespace {

double Binomial(int n, int k) {
  double r = 1.0;
  for (int i = 1; i <= k; ++i) r = r * (n - k + i) / i;
  return r;
}

// Coefficients of p(r) = q(t) with t = (r − a)/L, given q's coefficients in t.
std::vector<double> ShiftScale(const std::vector<double>& q, double a, double L) {
  const int n = static_cast<int>(q.size()) - 1;
  std::vector<double> g(q.size(), 0.0);
  for (int k = 0; k <= n; ++k) {
    // t^k = Σ_m C(k,m) r^m (−a)^(k−m) / L^k
    const double scale = q[k] / std::pow(L, k);
    for (int m = 0; m <= k; ++m) g[m] += scale * Binomial(k, m) * std::pow(-a, k - m);
  }
  return g;
}

}  // namespace

std::vector<double> BernsteinToMonomial(const std::vector<double>& bernstein, double r_root_m,
                                        double r_tip_m) {
  const int n = static_cast<int>(bernstein.size()) - 1;
  if (n < 0) return {};
  // Power form in t: t^i (1 − t)^(n−i) = Σ_j C(n−i, j) (−1)^j t^(i+j).
  std::vector<double> q(bernstein.size(), 0.0);
  for (int i = 0; i <= n; ++i) {
    for (int j = 0; j <= n - i; ++j) {
      q[i + j] += bernstein[i] * Binomial(n, i) * Binomial(n - i, j) * (j % 2 ? -1.0 : 1.0);
    }
  }
  return ShiftScale(q, r_root_m, r_tip_m - r_root_m);
}

std::vector<double> MonomialToBernstein(const std::vector<double>& gamma, double r_root_m,
                                        double r_tip_m) {
  const int n = static_cast<int>(gamma.size()) - 1;
  if (n < 0) return {};
  // Power form in t: r = a + L t.
  const double a = r_root_m, L = r_tip_m - r_root_m;
  std::vector<double> q(gamma.size(), 0.0);
  for (int m = 0; m <= n; ++m) {
    // (a + L t)^m = Σ_k C(m,k) a^(m−k) L^k t^k
    for (int k = 0; k <= m; ++k)
      q[k] += gamma[m] * Binomial(m, k) * std::pow(a, m - k) * std::pow(L, k);
  }
  // Power → Bernstein: b_i = Σ_{k≤i} C(i,k)/C(n,k) q_k.
  std::vector<double> b(gamma.size(), 0.0);
  for (int i = 0; i <= n; ++i) {
    for (int k = 0; k <= i; ++k) b[i] += Binomial(i, k) / Binomial(n, k) * q[k];
  }
  return b;
}

double EvaluatePolynomial(const std::vector<double>& gamma, double r) {
  double c = 0.0;
  for (std::size_t i = gamma.size(); i-- > 0;) c = c * r + gamma[i];
  return c;
}

PolynomialRange PolynomialRangeOn(const std::vector<double>& gamma, double a, double b) {
  PolynomialRange out;
  auto consider = [&](double r) {
    const double v = EvaluatePolynomial(gamma, r);
    if (v < out.min) {
      out.min = v;
      out.argmin = r;
    }
    if (v > out.max) {
      out.max = v;
      out.argmax = r;
    }
  };
  out.min = out.max = EvaluatePolynomial(gamma, a);
  out.argmin = out.argmax = a;
  consider(b);
  std::vector<double> d;
  for (std::size_t i = 1; i < gamma.size(); ++i) d.push_back(gamma[i] * static_cast<double>(i));
  if (d.empty()) return out;
  // A degree-5 derivative has at most 5 roots; 256 cells separate any pair
  // that matters for a chord (a double root inside one cell is an
  // inflection, not an extreme, unless it is also caught as a cell end).
  constexpr int kCells = 256;
  auto dp = [&](double r) { return EvaluatePolynomial(d, r); };
  double lo = a, d_lo = dp(a);
  for (int k = 1; k <= kCells; ++k) {
    const double hi = k == kCells ? b : a + (b - a) * k / kCells;
    const double d_hi = dp(hi);
    if (d_lo == 0.0) consider(lo);
    if ((d_lo < 0.0 && d_hi > 0.0) || (d_lo > 0.0 && d_hi < 0.0)) {
      const auto root =
          models::BrentRoot(dp, lo, hi, d_lo, d_hi, 1e-15 * std::max(1.0, std::abs(b)));
      if (root) consider(*root);
    }
    lo = hi;
    d_lo = d_hi;
  }
  return out;
}

}  // namespace samara::design
