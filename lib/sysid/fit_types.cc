#include "lib/sysid/fit_types.h"

#include <algorithm>
#include <cmath>

#include <Eigen/SVD>
#include <fmt/format.h>

namespace samara::sysid {
namespace {

// A parameter's share of the null space above this makes it one the data
// do not determine (the components of determined parameters are rounding).
constexpr double kNullSpaceShare = 1e-4;

// J with unit-norm columns (zero columns stay zero), and the norms.
Eigen::MatrixXd Equilibrate(const Eigen::MatrixXd& jacobian, Eigen::VectorXd* norms) {
  *norms = jacobian.colwise().norm().transpose();
  Eigen::MatrixXd scaled = jacobian;
  for (Eigen::Index j = 0; j < jacobian.cols(); ++j) {
    if ((*norms)(j) > 0.0 && std::isfinite((*norms)(j))) {
      scaled.col(j) /= (*norms)(j);
    } else {
      scaled.col(j).setZero();
      (*norms)(j) = 1.0;
    }
  }
  return scaled;
}

int RankOf(const Eigen::VectorXd& singular_values) {
  if (singular_values.size() == 0 || !(singular_values(0) > 0.0)) return 0;
  int rank = 0;
  for (Eigen::Index k = 0; k < singular_values.size(); ++k) {
    rank += singular_values(k) > kRankTolerance * singular_values(0);
  }
  return rank;
}

// (JᵀJ)⁺ Jᵀ on the identified subspace: D⁻¹ V_r S_r⁻¹ U_rᵀ.
Eigen::MatrixXd PseudoInverse(const Eigen::MatrixXd& jacobian) {
  Eigen::VectorXd norms;
  const Eigen::MatrixXd scaled = Equilibrate(jacobian, &norms);
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(scaled, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const int rank = RankOf(svd.singularValues());
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(jacobian.cols(), jacobian.rows());
  for (int k = 0; k < rank; ++k) {
    out += svd.matrixV().col(k) * (svd.matrixU().col(k).transpose() / svd.singularValues()(k));
  }
  return norms.cwiseInverse().asDiagonal() * out;
}

}  // namespace

ResidualSummary SummarizeResiduals(std::vector<double> residuals, int num_parameters) {
  ResidualSummary s;
  double ssr = 0.0;
  for (double r : residuals) ssr += r * r;
  const int n = static_cast<int>(residuals.size());
  s.rmse = n > 0 ? std::sqrt(ssr / n) : 0.0;
  s.sd = n > num_parameters ? std::sqrt(ssr / (n - num_parameters)) : 0.0;
  for (int i = 0; i < n; ++i) {
    if (s.sd > 0.0 && std::abs(residuals[i]) > 3.0 * s.sd) s.outliers.push_back(i);
  }
  s.residuals = std::move(residuals);
  return s;
}

QuantityRange RangeOf(std::string quantity, std::string unit, const std::vector<double>& values) {
  QuantityRange range{std::move(quantity), std::move(unit), 0.0, 0.0};
  bool any = false;
  for (double v : values) {
    if (!std::isfinite(v)) continue;
    range.min = any ? std::min(range.min, v) : v;
    range.max = any ? std::max(range.max, v) : v;
    any = true;
  }
  return range;
}

void AnalyzeJacobian(const Eigen::MatrixXd& jacobian, Identification* id) {
  const Eigen::Index p = jacobian.cols();
  id->singular_values.clear();
  id->not_identifiable.clear();
  if (p == 0) {
    id->rank = 0;
    id->condition_number = 0.0;
    return;
  }
  Eigen::VectorXd norms;
  const Eigen::MatrixXd scaled = Equilibrate(jacobian, &norms);
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(scaled, Eigen::ComputeFullV);
  const Eigen::VectorXd sv = svd.singularValues();
  id->rank = RankOf(sv);
  for (Eigen::Index k = 0; k < p; ++k) {
    id->singular_values.push_back(k < sv.size() ? sv(k) : 0.0);
  }
  const double smallest = id->singular_values.back();
  id->condition_number = smallest > 0.0 ? id->singular_values.front() / smallest
                                        : std::numeric_limits<double>::infinity();
  for (Eigen::Index j = 0; j < p; ++j) {
    const bool no_effect = !(jacobian.col(j).norm() > 0.0);
    double share = 0.0;
    for (Eigen::Index k = id->rank; k < p; ++k) share += svd.matrixV()(j, k) * svd.matrixV()(j, k);
    if (no_effect || std::sqrt(share) > kNullSpaceShare) {
      id->not_identifiable.push_back(j < static_cast<Eigen::Index>(id->parameters.size())
                                         ? id->parameters[j]
                                         : fmt::format("parameter {}", j));
    }
  }
}

Eigen::MatrixXd NormalMatrixPseudoInverse(const Eigen::MatrixXd& jacobian) {
  const Eigen::MatrixXd a = PseudoInverse(jacobian);
  return a * a.transpose();
}

Eigen::VectorXd Leverages(const Eigen::MatrixXd& jacobian) {
  return (jacobian * PseudoInverse(jacobian)).diagonal();
}

Eigen::MatrixXd SandwichCovariance(const Eigen::MatrixXd& jacobian,
                                   const Eigen::VectorXd& variance) {
  const Eigen::MatrixXd a = PseudoInverse(jacobian);
  return a * variance.asDiagonal() * a.transpose();
}

void CheckBounds(const std::vector<double>& values, const std::vector<double>& lower,
                 const std::vector<double>& upper, Identification* id) {
  for (std::size_t j = 0; j < values.size(); ++j) {
    const double span = upper[j] - lower[j];
    const double tol = std::isfinite(span) ? kBoundTolerance * span : 0.0;
    const std::string& name =
        j < id->parameters.size() ? id->parameters[j] : id->parameters.emplace_back("?");
    if (std::abs(values[j] - lower[j]) <= tol || values[j] < lower[j]) {
      id->at_bounds.push_back(name);
      id->bound_text.push_back(fmt::format("{} = {:.6g} (lower bound {:.6g})", name, values[j], lower[j]));
    } else if (std::abs(values[j] - upper[j]) <= tol || values[j] > upper[j]) {
      id->at_bounds.push_back(name);
      id->bound_text.push_back(fmt::format("{} = {:.6g} (upper bound {:.6g})", name, values[j], upper[j]));
    }
  }
}

std::vector<double> StandardErrors(const Eigen::MatrixXd& covariance, Identification* id) {
  const Eigen::Index p = covariance.rows();
  std::vector<double> se(p, kNotIdentifiableSe);
  std::vector<bool> known(p, true);
  for (Eigen::Index j = 0; j < p; ++j) {
    const std::string& name = j < static_cast<Eigen::Index>(id->parameters.size()) ? id->parameters[j] : "";
    // No SE for a direction the data do not see, nor for a parameter held
    // by its bound (the curvature there says nothing about the data).
    known[j] = std::find(id->not_identifiable.begin(), id->not_identifiable.end(), name) ==
                   id->not_identifiable.end() &&
               std::find(id->at_bounds.begin(), id->at_bounds.end(), name) == id->at_bounds.end() &&
               covariance(j, j) >= 0.0 && std::isfinite(covariance(j, j));
    if (known[j]) se[j] = std::sqrt(covariance(j, j));
  }
  id->correlation = Eigen::MatrixXd::Zero(p, p);
  for (Eigen::Index i = 0; i < p; ++i) {
    for (Eigen::Index j = 0; j < p; ++j) {
      if (!known[i] || !known[j]) continue;
      id->correlation(i, j) =
          i == j ? 1.0 : (se[i] > 0.0 && se[j] > 0.0 ? covariance(i, j) / (se[i] * se[j]) : 0.0);
    }
  }
  return se;
}

void SetReason(Identification* id) {
  std::vector<std::string> parts;
  if (!id->converged) {
    parts.push_back(id->convergence.empty() ? "the solver did not converge"
                                            : "the solver did not converge (" + id->convergence + ")");
  }
  if (!id->bound_text.empty()) {
    parts.push_back(fmt::format("{} {} on {} bound{}: {}", id->at_bounds.size() == 1 ? "parameter" : "parameters",
                                fmt::join(id->at_bounds, ", "),
                                id->at_bounds.size() == 1 ? "its" : "their",
                                id->at_bounds.size() == 1 ? "" : "s", fmt::join(id->bound_text, ", ")));
  }
  const int p = static_cast<int>(id->parameters.size());
  if (id->rank < p) {
    const std::string kind =
        id->condition_number > 1e12
            ? "singular covariance"
            : fmt::format("ill-conditioned covariance (condition number {:.3g})", id->condition_number);
    std::string text = fmt::format("{} (rank {} of {}): the data do not determine {}", kind,
                                   id->rank, p, fmt::join(id->not_identifiable, ", "));
    for (const PinnedCombination& c : id->pinned) {
      text += fmt::format("; they pin {} = {} = {:.6g} ± {:.3g}{}{}{}", c.name, c.definition,
                          c.estimate.value, c.estimate.se, c.unit.empty() ? "" : " ", c.unit,
                          c.meaning.empty() ? "" : " (" + c.meaning + ")");
    }
    parts.push_back(text);
  }
  parts.insert(parts.end(), id->failures.begin(), id->failures.end());
  id->reason = fmt::format("{}", fmt::join(parts, "; "));
}

}  // namespace samara::sysid
