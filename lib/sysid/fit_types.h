// Pieces shared by every identification result: estimates, residual
// summaries, the range of the data a fit was made from, and whether (and
// how well) the data identified the parameters.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace samara::sysid {

/// An estimate with its standard error. Which covariance the SE comes from
/// is each fit's Identification::covariance. The SE is NaN for a parameter
/// the data do not determine (Identification::not_identifiable): callers
/// print and write no number for it.
struct Estimate {
  double value = 0.0;
  double se = 0.0;
};

/// Residuals (measured − predicted) of one measured quantity, input order.
struct ResidualSummary {
  std::vector<double> residuals;
  double rmse = 0.0;          ///< sqrt(SSR / n) (the paper's RMSE)
  double sd = 0.0;            ///< s = sqrt(SSR / (n − p))
  std::vector<int> outliers;  ///< indices with |residual| > 3 s
};

/// Builds the summary of residuals from a fit with p parameters (the p that
/// these residuals carry; for joint fits the caller passes its share).
ResidualSummary SummarizeResiduals(std::vector<double> residuals, int num_parameters);

/// The span of one quantity over the data a fit was made from (`samara
/// model` warns and refuses outside it, see README "Extrapolation").
struct QuantityRange {
  std::string quantity;  ///< as the CSV column or JSON key, e.g. "u_m", "alpha_deg"
  std::string unit;
  double min = 0.0;
  double max = 0.0;
};

/// min and max of `values` (finite values only; 0, 0 when none).
QuantityRange RangeOf(std::string quantity, std::string unit, const std::vector<double>& values);

/// A combination of parameters the data do determine where the parameters
/// themselves are not (a rank-deficient Jacobian), with its standard error.
struct PinnedCombination {
  std::string name;        ///< e.g. "k"
  std::string definition;  ///< e.g. "c1 (c2 - X0)"
  std::string meaning;     ///< e.g. "thrust = k omega^2 at v_s = 0"
  std::string unit;
  Estimate estimate;
};

/// Singular values of the Jacobian with unit-norm columns below this
/// fraction of the largest are directions the data cannot see: they set
/// the rank. A condition number above 1/kRankTolerance (two parameters
/// correlated beyond 1 − 5e-13) is an ill-conditioned covariance, treated
/// like a singular one.
inline constexpr double kRankTolerance = 1e-6;
/// A parameter within this fraction of its bounds' span of a bound is on it.
inline constexpr double kBoundTolerance = 1e-6;

/// Whether a fit identified its parameters and how well the data determine
/// them. Every fit of lib/sysid fills one; a fit that did not identify is
/// still returned (its estimates as found), with `reason` saying why, and
/// the CLI exits kExitNotIdentified for it.
struct Identification {
  std::vector<std::string> parameters;  ///< names, in the covariance's order
  bool converged = true;
  std::string convergence;  ///< how the solver ended (empty for closed forms)
  std::vector<std::string> at_bounds;  ///< parameters on (within kBoundTolerance of) a bound
  std::vector<std::string> bound_text;  ///< "C_L1 = 5 (upper bound 5)" per at_bounds entry
  int rank = 0;
  /// Of the Jacobian (or design matrix) with unit-norm columns, descending.
  std::vector<double> singular_values;
  double condition_number = 0.0;  ///< largest / smallest (+inf when singular)
  /// Parameters with a component in the Jacobian's null space: no standard
  /// error is reported for them.
  std::vector<std::string> not_identifiable;
  /// Correlation of the reported covariance (0 rows/columns for the
  /// parameters in not_identifiable).
  Eigen::MatrixXd correlation;
  std::string covariance;  ///< which covariance the standard errors are from
  std::vector<PinnedCombination> pinned;
  /// Other reasons the estimate cannot be used (e.g. constants that are not
  /// physical), each a phrase for the reason line.
  std::vector<std::string> failures;
  std::string reason;  ///< why the fit did not identify; empty when it did

  bool identified() const { return reason.empty(); }
};

/// Rank, singular values, condition number and not_identifiable from the
/// Jacobian J (m residuals × p parameters) at the estimate, into `id`
/// (whose `parameters` name J's columns).
void AnalyzeJacobian(const Eigen::MatrixXd& jacobian, Identification* id);

/// (JᵀJ)⁺ on the identified subspace: the pseudo-inverse of the normal
/// matrix through the SVD of J, dropping the directions below
/// kRankTolerance (after column equilibration, undone in the result).
Eigen::MatrixXd NormalMatrixPseudoInverse(const Eigen::MatrixXd& jacobian);

/// Diagonal of the hat matrix J (JᵀJ)⁺ Jᵀ: the leverage of each residual.
Eigen::VectorXd Leverages(const Eigen::MatrixXd& jacobian);

/// The sandwich (robust) covariance of the least-squares estimate,
/// (JᵀJ)⁺ Jᵀ diag(variance) J (JᵀJ)⁺, for residual variances `variance`.
Eigen::MatrixXd SandwichCovariance(const Eigen::MatrixXd& jacobian,
                                   const Eigen::VectorXd& variance);

/// Adds to `id` every parameter within kBoundTolerance of its bound.
void CheckBounds(const std::vector<double>& values, const std::vector<double>& lower,
                 const std::vector<double>& upper, Identification* id);

/// Standard errors and correlation from `covariance` (p × p, the order of
/// id->parameters): NaN SE for the parameters in not_identifiable or
/// at_bounds (call CheckBounds first).
std::vector<double> StandardErrors(const Eigen::MatrixXd& covariance, Identification* id);

/// Sets id->reason from convergence, bounds, rank and conditioning (empty
/// when the fit identified), most important first, one line.
void SetReason(Identification* id);

inline constexpr double kNotIdentifiableSe = std::numeric_limits<double>::quiet_NaN();

}  // namespace samara::sysid
