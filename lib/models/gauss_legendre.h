// Gauss–Legendre quadrature rules, computed (not tabulated).
#pragma once

#include <vector>

namespace samara::models {

/// An n-point rule on [-1, 1]: ∫f ≈ Σ weights[k] f(nodes[k]); nodes ascending.
struct QuadratureRule {
  std::vector<double> nodes;
  std::vector<double> weights;
};

/// Nodes and weights of the n-point Gauss–Legendre rule (n ≥ 1), by Newton
/// iteration on the Legendre polynomial P_n; exact for polynomials of degree
/// ≤ 2n − 1.
QuadratureRule GaussLegendre(int n);

}  // namespace samara::models
