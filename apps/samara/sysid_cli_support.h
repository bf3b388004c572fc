// Shared pieces of the identification and model commands: flag
// validators, turning a Status into the one-line CommandError, the
// operator's summary tables, and residual/outlier reporting.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "apps/samara/commands.h"
#include "lib/common/status.h"
#include "lib/inputs/ranges.h"
#include "lib/sysid/fit_types.h"

#include <Eigen/Core>

namespace samara::cli {

/// Flag validators. CLI11's own PositiveNumber lets "nan" through (every
/// comparison with NaN is false), so these check finiteness first.
CLI::Validator FiniteNumber();
CLI::Validator PositiveFiniteNumber();
CLI::Validator NonNegativeFiniteNumber();
/// Finite and strictly between lo and hi.
CLI::Validator OpenInterval(double lo, double hi);
/// Within a PlausibleRange of lib/inputs/ranges.h (README, "Input ranges").
CLI::Validator PlausibleNumber(const inputs::PlausibleRange& range);

/// Throws CommandError{status.message()} when status is not OK.
void ThrowIfError(const Status& status);

template <typename T>
T ValueOrThrow(Result<T> result) {
  ThrowIfError(result.status());
  return std::move(result).value();
}

/// Prefixes a library error with its input's name ("M.csv: too few ...").
Status WithSource(const Status& status, const std::string& source);

/// Writes `value` to `path` (atomically) when path is not empty.
void WriteJsonOrThrow(const std::string& path, const nlohmann::json& value);

double DegToRad(double degrees);
double RadToDeg(double radians);

/// Columns aligned by display width (UTF-8 aware); `right` marks the
/// columns to right-align. Every line starts with `indent`. A column of
/// numbers that are not all integers is printed in one format: fixed with
/// one number of decimals, or scientific when a cell has an exponent, a
/// value is below 1e-3 or from 1e6 up, or the values span more than two
/// decades (empty and "-" cells left as they are).
std::string FormatTextTable(const std::vector<std::string>& header,
                            const std::vector<std::vector<std::string>>& rows,
                            const std::vector<bool>& right, const std::string& indent = "  ");

/// A fitted parameter for the operator's table.
struct ParameterLine {
  std::string name;
  double value = 0.0;
  double se = 0.0;
  std::string unit;
};
/// "parameter  value  SE  unit" table.
std::string FormatParameterTable(const std::vector<ParameterLine>& parameters);

/// Number formatting of the summaries: 6 and 3 significant digits, so a
/// column never grows past a dozen characters whatever the value; "—" for
/// a value that is not finite (an SE the data do not determine).
std::string FormatValue(double value);
std::string FormatSe(double se);

/// `name` and `name_se` (null when the data do not determine it).
void EstimateJson(nlohmann::json* out, const std::string& name, const sysid::Estimate& e);

/// The identification keys of every sysid JSON: `converged` (false when the
/// fit did not identify, for whatever reason), `solver_converged`, `reason`
/// (null when identified), `at_bounds`, `not_identifiable`, `pinned`
/// [{name, definition, meaning, unit, value, se}], `identifiability`
/// {parameters, rank, condition_number, singular_values, correlation},
/// `covariance` (the matrix, null entries where not identifiable),
/// `covariance_order` and `covariance_method` (which covariance it is).
void IdentificationToJson(const sysid::Identification& id, const Eigen::MatrixXd& covariance,
                          nlohmann::json* out);

/// `data_range`: {quantity: {min, max, unit}}.
void DataRangeToJson(const std::vector<sysid::QuantityRange>& ranges, nlohmann::json* out);

/// The summary's lines on the covariance, identifiability, pinned
/// combinations and, when the fit did not identify, why.
std::string IdentificationSummary(const sysid::Identification& id);

/// The path ("configs[3].C_T_se") of the first non-finite number in
/// `value`, if any.
std::optional<std::string> FirstNonFinite(const nlohmann::json& value, const std::string& path = "");

/// The end of every sysid command: checks that every number of `out` is
/// finite (else the fit is marked not identified, naming the key), writes
/// `out` to `json_path` (when given), and throws CommandError with
/// kExitNotIdentified ("SOURCE: not identified: REASON") when the fit did
/// not identify. The JSON is written either way, so a failed fit is on
/// record with `converged: false` and its reason.
void FinishFit(nlohmann::json out, const sysid::Identification& id, const std::string& json_path,
               const std::string& source);

/// `samara model` against the data a fit was made from: a value outside a
/// quantity's data_range draws a warning; one beyond the margin
/// (kExtrapolationMargin of the range's span past either end) is refused
/// unless the operator passes --extrapolate (README, "Extrapolation").
inline constexpr double kExtrapolationMargin = 0.25;
class ExtrapolationCheck {
 public:
  ExtrapolationCheck(std::vector<sysid::QuantityRange> ranges, std::string source)
      : ranges_(std::move(ranges)), source_(std::move(source)) {}
  /// Checks `value` of `quantity` (nothing when the fit has no range for it).
  void Check(const std::string& quantity, double value);
  /// Prints the warnings on stderr; throws CommandError (kExitBadInput) for
  /// the first refusal unless `allow`; adds `extrapolation` to `out`.
  void Finish(bool allow, nlohmann::json* out) const;

 private:
  std::vector<sysid::QuantityRange> ranges_;
  std::string source_;
  std::vector<std::string> warnings_, refusals_;
  nlohmann::json checked_ = nlohmann::json::array();
};

/// Throws CommandError for a fit's library error: kExitNotIdentified for
/// INTERNAL (no usable estimate), kExitBadInput otherwise.
void ThrowIfFitError(const Status& status);

/// One measured series of a fit and where its points came from.
struct ResidualSeries {
  std::string quantity;  ///< the CSV column, e.g. "omega"
  std::string unit;
  const sysid::ResidualSummary* summary = nullptr;
  std::vector<int> lines;  ///< CSV line of each residual
};

/// Collects residuals and outliers of several series for the JSON
/// (`residuals`: {quantity: [...]}, `residual_sd`, `outliers`: [{line,
/// quantity, residual, sd}]) and the summary ("RMSE ...", outlier lines).
class ResidualReport {
 public:
  explicit ResidualReport(std::string source) : source_(std::move(source)) {}
  void Add(ResidualSeries series);
  /// Adds `residuals`, `residual_sd` and `outliers` to `json`.
  void AddToJson(nlohmann::json* json) const;
  /// "  RMSE omega: 24.9 rad/s (n = 15)" lines then the outlier lines.
  std::string Summary() const;
  std::size_t num_outliers() const;

 private:
  std::string source_;
  std::vector<ResidualSeries> series_;
};

}  // namespace samara::cli
