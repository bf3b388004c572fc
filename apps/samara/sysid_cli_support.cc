#include "apps/samara/sysid_cli_support.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <numbers>
#include <optional>
#include <utility>

#include <fmt/format.h>

#include "apps/samara/command_io.h"
#include "apps/samara/exit_codes.h"
#include "apps/samara/json_output.h"
#include "lib/common/csv_reader.h"

namespace samara::cli {
namespace {

// CLI11 hands validators the raw text; parse it the way the option will.
bool ParseFlagNumber(const std::string& text, double* value) {
  const std::optional<double> parsed = ParseCsvNumber(text);
  if (!parsed) return false;
  *value = *parsed;
  return true;
}

std::size_t DisplayWidth(const std::string& text) {
  std::size_t width = 0;
  for (unsigned char c : text) width += (c & 0xC0) != 0x80;
  return width;
}

// A cell as FormatValue/FormatSe or a fixed format print it: [-+]digits
// [.digits][e[-+]digits], decimal only (no hex, no nan/inf).
struct NumberCell {
  double value = 0.0;
  bool integer = true;      // no '.' and no exponent
  bool scientific = false;  // printed with an exponent
  int significant = 0;      // digits shown, leading zeros not counted
};

std::optional<NumberCell> ParseNumberCell(const std::string& text) {
  std::size_t i = 0;
  if (i < text.size() && (text[i] == '-' || text[i] == '+')) ++i;
  NumberCell cell;
  bool digits = false, leading = true;
  int shown = 0;
  for (; i < text.size() && (std::isdigit(static_cast<unsigned char>(text[i])) || text[i] == '.');
       ++i) {
    if (text[i] == '.') {
      if (!cell.integer) return std::nullopt;
      cell.integer = false;
      continue;
    }
    digits = true;
    if (text[i] != '0') leading = false;
    if (!leading) ++shown;
  }
  if (!digits) return std::nullopt;
  if (i < text.size() && (text[i] == 'e' || text[i] == 'E')) {
    cell.integer = false;
    cell.scientific = true;
    ++i;
    if (i < text.size() && (text[i] == '-' || text[i] == '+')) ++i;
    const std::size_t exponent_start = i;
    while (i < text.size() && std::isdigit(static_cast<unsigned char>(text[i]))) ++i;
    if (i == exponent_start) return std::nullopt;
  }
  if (i != text.size()) return std::nullopt;
  cell.value = std::strtod(text.c_str(), nullptr);
  if (!std::isfinite(cell.value)) return std::nullopt;
  cell.significant = std::max(shown, 1);
  return cell;
}

// One number format per column: a column whose cells are all numbers (an
// empty or "-" cell aside) and not all integers is rewritten in one
// notation with the digits its most precise cell shows: fixed with as many
// decimals as the cells need when no cell was printed with an exponent and
// every value lies in [1e-3, 1e6) within two decades of the others, else
// scientific ("1.23457e-04").
void HarmonizeNumberColumns(std::vector<std::vector<std::string>>* rows, std::size_t columns) {
  for (std::size_t col = 0; col < columns; ++col) {
    std::vector<std::pair<std::size_t, NumberCell>> cells;
    bool numeric = true, all_integer = true;
    for (std::size_t r = 0; r < rows->size() && numeric; ++r) {
      if (col >= (*rows)[r].size()) continue;
      const std::string& text = (*rows)[r][col];
      if (text.empty() || text == "-" || text == "—") continue;  // "—": no value (an SE not determined)
      const std::optional<NumberCell> cell = ParseNumberCell(text);
      if (!cell) {
        numeric = false;
        break;
      }
      all_integer &= cell->integer;
      cells.emplace_back(r, *cell);
    }
    if (!numeric || all_integer || cells.empty()) continue;
    int significant = 1;
    bool fixed = true;
    int decimals = 0;
    int min_exponent = 1000, max_exponent = -1000;
    for (const auto& [r, cell] : cells) {
      significant = std::max(significant, cell.significant);
      const double magnitude = std::abs(cell.value);
      if (cell.scientific) fixed = false;  // the caller chose it for some value
      if (magnitude == 0.0) continue;
      if (magnitude < 1e-3 || magnitude >= 1e6) fixed = false;
      const int exponent = static_cast<int>(std::floor(std::log10(magnitude)));
      min_exponent = std::min(min_exponent, exponent);
      max_exponent = std::max(max_exponent, exponent);
    }
    // Over more than two decades, fixed decimals would show the largest
    // values with digits they do not have.
    if (max_exponent - min_exponent > 2) fixed = false;
    if (fixed) {
      for (const auto& [r, cell] : cells) {
        const double magnitude = std::abs(cell.value);
        if (magnitude == 0.0) continue;
        const int exponent = static_cast<int>(std::floor(std::log10(magnitude)));
        decimals = std::max(decimals, cell.significant - 1 - exponent);
      }
      decimals = std::min(decimals, 9);
    }
    for (const auto& [r, cell] : cells) {
      (*rows)[r][col] = fixed ? fmt::format("{:.{}f}", cell.value, decimals)
                              : fmt::format("{:.{}e}", cell.value, significant - 1);
    }
  }
}

}  // namespace

CLI::Validator FiniteNumber() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        double value = 0.0;
        if (!ParseFlagNumber(text, &value)) return "'" + text + "' is not a number";
        if (!std::isfinite(value)) return "'" + text + "' is not a finite number";
        return {};
      },
      "FINITE");
}

CLI::Validator PositiveFiniteNumber() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        double value = 0.0;
        if (!ParseFlagNumber(text, &value)) return "'" + text + "' is not a number";
        if (!std::isfinite(value)) return "'" + text + "' is not a finite number";
        if (!(value > 0.0)) return "'" + text + "' must be positive";
        return {};
      },
      "POSITIVE");
}

CLI::Validator NonNegativeFiniteNumber() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        double value = 0.0;
        if (!ParseFlagNumber(text, &value)) return "'" + text + "' is not a number";
        if (!std::isfinite(value)) return "'" + text + "' is not a finite number";
        if (value < 0.0) return "'" + text + "' must not be negative";
        return {};
      },
      "NONNEGATIVE");
}

CLI::Validator OpenInterval(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        double value = 0.0;
        if (!ParseFlagNumber(text, &value)) return "'" + text + "' is not a number";
        if (!std::isfinite(value)) return "'" + text + "' is not a finite number";
        if (!(value > lo && value < hi)) {
          return fmt::format("'{}' is not strictly between {} and {}", text, lo, hi);
        }
        return {};
      },
      fmt::format("({}, {})", lo, hi));
}

CLI::Validator PlausibleNumber(const inputs::PlausibleRange& range) {
  return CLI::Validator(
      [range](std::string& text) -> std::string {
        double value = 0.0;
        if (!ParseFlagNumber(text, &value)) return "'" + text + "' is not a number";
        if (!std::isfinite(value)) return "'" + text + "' is not a finite number";
        if (value < range.min || value > range.max) return inputs::OutsideRangeText(value, range);
        return {};
      },
      fmt::format("[{:g}, {:g}] {}", range.min, range.max, range.unit));
}

void ThrowIfError(const Status& status) {
  if (!status.ok()) throw CommandError{status.message()};
}

Status WithSource(const Status& status, const std::string& source) {
  if (status.ok()) return status;
  return Status(status.code(), fmt::format("{}: {}", source, status.message()));
}

void WriteJsonOrThrow(const std::string& path, const nlohmann::json& value) {
  if (path.empty()) return;
  WriteOutputOrThrow(path, JsonText(value));
}

double DegToRad(double degrees) { return degrees * std::numbers::pi / 180.0; }
double RadToDeg(double radians) { return radians * 180.0 / std::numbers::pi; }

std::string FormatTextTable(const std::vector<std::string>& header,
                            const std::vector<std::vector<std::string>>& given_rows,
                            const std::vector<bool>& right, const std::string& indent) {
  std::vector<std::vector<std::string>> rows = given_rows;
  HarmonizeNumberColumns(&rows, header.size());
  std::vector<std::size_t> width(header.size(), 0);
  auto measure = [&](const std::vector<std::string>& row) {
    for (std::size_t i = 0; i < row.size() && i < width.size(); ++i) {
      width[i] = std::max(width[i], DisplayWidth(row[i]));
    }
  };
  measure(header);
  for (const auto& row : rows) measure(row);
  auto format_row = [&](const std::vector<std::string>& row) {
    std::string line = indent;
    for (std::size_t i = 0; i < row.size() && i < width.size(); ++i) {
      const std::size_t pad = width[i] - DisplayWidth(row[i]);
      const bool last = i + 1 == row.size();
      if (i > 0) line += "  ";
      if (i < right.size() && right[i]) {
        line += std::string(pad, ' ') + row[i];
      } else {
        line += row[i];
        if (!last) line += std::string(pad, ' ');
      }
    }
    return line + "\n";
  };
  std::string text = format_row(header);
  for (const auto& row : rows) text += format_row(row);
  return text;
}

std::string FormatValue(double value) {
  return std::isfinite(value) ? fmt::format("{:.6g}", value) : "—";
}
std::string FormatSe(double se) { return std::isfinite(se) ? fmt::format("{:.3g}", se) : "—"; }

void EstimateJson(nlohmann::json* out, const std::string& name, const sysid::Estimate& e) {
  (*out)[name] = e.value;
  (*out)[name + "_se"] = std::isfinite(e.se) ? nlohmann::json(e.se) : nlohmann::json(nullptr);
}

void IdentificationToJson(const sysid::Identification& id, const Eigen::MatrixXd& covariance,
                          nlohmann::json* out) {
  using nlohmann::json;
  (*out)["converged"] = id.identified();
  (*out)["solver_converged"] = id.converged;
  (*out)["reason"] = id.identified() ? json(nullptr) : json(id.reason);
  (*out)["at_bounds"] = id.at_bounds;
  (*out)["not_identifiable"] = id.not_identifiable;
  json pinned = json::array();
  for (const sysid::PinnedCombination& c : id.pinned) {
    pinned.push_back({{"name", c.name},
                      {"definition", c.definition},
                      {"meaning", c.meaning},
                      {"unit", c.unit},
                      {"value", c.estimate.value},
                      {"se", c.estimate.se}});
  }
  (*out)["pinned"] = std::move(pinned);
  auto known = [&](std::size_t j) {
    auto listed = [&](const std::vector<std::string>& names) {
      return std::find(names.begin(), names.end(), id.parameters[j]) != names.end();
    };
    return j < id.parameters.size() && !listed(id.not_identifiable) && !listed(id.at_bounds);
  };
  const std::size_t p = id.parameters.size();
  json correlation = json::array(), matrix = json::array();
  for (std::size_t i = 0; i < p; ++i) {
    json crow = json::array(), mrow = json::array();
    for (std::size_t j = 0; j < p; ++j) {
      const bool ok = known(i) && known(j);
      crow.push_back(ok && i < static_cast<std::size_t>(id.correlation.rows())
                         ? json(id.correlation(i, j))
                         : json(nullptr));
      mrow.push_back(ok && i < static_cast<std::size_t>(covariance.rows()) &&
                             j < static_cast<std::size_t>(covariance.cols())
                         ? json(covariance(i, j))
                         : json(nullptr));
    }
    correlation.push_back(std::move(crow));
    matrix.push_back(std::move(mrow));
  }
  (*out)["identifiability"] = {{"parameters", id.parameters},
                               {"rank", id.rank},
                               {"condition_number", std::isfinite(id.condition_number)
                                                        ? json(id.condition_number)
                                                        : json(nullptr)},
                               {"singular_values", id.singular_values},
                               {"correlation", std::move(correlation)}};
  // `covariance` stays the matrix it always was (lib/design reads it);
  // which covariance it is goes beside it.
  (*out)["covariance"] = std::move(matrix);
  (*out)["covariance_order"] = id.parameters;
  (*out)["covariance_method"] = id.covariance;
}

void DataRangeToJson(const std::vector<sysid::QuantityRange>& ranges, nlohmann::json* out) {
  nlohmann::json json = nlohmann::json::object();
  for (const sysid::QuantityRange& r : ranges) {
    json[r.quantity] = {{"min", r.min}, {"max", r.max}, {"unit", r.unit}};
  }
  (*out)["data_range"] = std::move(json);
}

std::string IdentificationSummary(const sysid::Identification& id) {
  std::string text = fmt::format("  covariance: {}\n", id.covariance);
  if (!id.parameters.empty()) {
    // The strongest correlation, the first thing to look at when SEs are large.
    double worst = 0.0;
    std::string pair;
    for (Eigen::Index i = 0; i < id.correlation.rows(); ++i) {
      for (Eigen::Index j = i + 1; j < id.correlation.cols(); ++j) {
        if (std::abs(id.correlation(i, j)) > std::abs(worst)) {
          worst = id.correlation(i, j);
          pair = id.parameters[i] + ", " + id.parameters[j];
        }
      }
    }
    text += fmt::format("  identifiability: rank {} of {}, condition number {}", id.rank,
                        id.parameters.size(), FormatSe(id.condition_number));
    if (!pair.empty()) text += fmt::format(", largest correlation {:+.4f} ({})", worst, pair);
    text += "\n";
  }
  if (!id.not_identifiable.empty()) {
    text += fmt::format("  not identifiable from these data (no standard error): {}\n",
                        fmt::join(id.not_identifiable, ", "));
  }
  if (!id.pinned.empty()) {
    std::vector<std::vector<std::string>> rows;
    for (const sysid::PinnedCombination& c : id.pinned) {
      rows.push_back({c.name, c.definition, FormatValue(c.estimate.value), FormatSe(c.estimate.se),
                      c.unit, c.meaning});
    }
    text += "  what the data do determine:\n";
    text += FormatTextTable({"combination", "definition", "value", "SE", "unit", "meaning"}, rows,
                            {false, false, true, true, false, false}, "    ");
  }
  if (!id.identified()) text += fmt::format("  NOT IDENTIFIED: {}\n", id.reason);
  return text;
}

std::optional<std::string> FirstNonFinite(const nlohmann::json& value, const std::string& path) {
  if (value.is_number_float() && !std::isfinite(value.get<double>())) return path;
  if (value.is_object()) {
    for (const auto& [key, item] : value.items()) {
      if (auto found = FirstNonFinite(item, path.empty() ? key : path + "." + key)) return found;
    }
  } else if (value.is_array()) {
    for (std::size_t i = 0; i < value.size(); ++i) {
      if (auto found = FirstNonFinite(value[i], fmt::format("{}[{}]", path, i))) return found;
    }
  }
  return std::nullopt;
}

void FinishFit(nlohmann::json out, const sysid::Identification& id, const std::string& json_path,
               const std::string& source) {
  std::string reason = id.identified() ? "" : id.reason;
  if (const std::optional<std::string> key = FirstNonFinite(out, "")) {
    reason = fmt::format("the fit produced a non-finite {}{}", *key,
                         reason.empty() ? "" : "; " + reason);
    out["converged"] = false;
    out["reason"] = reason;
  }
  WriteJsonOrThrow(json_path, out);
  if (!reason.empty()) {
    throw CommandError{fmt::format("{}: not identified: {}", source, reason), kExitNotIdentified};
  }
}

void ExtrapolationCheck::Check(const std::string& quantity, double value) {
  for (const sysid::QuantityRange& r : ranges_) {
    if (r.quantity != quantity) continue;
    const double margin = kExtrapolationMargin * (r.max - r.min);
    const bool inside = value >= r.min && value <= r.max;
    const bool refused = value < r.min - margin || value > r.max + margin;
    checked_.push_back({{"quantity", quantity},
                        {"value", value},
                        {"min", r.min},
                        {"max", r.max},
                        {"unit", r.unit},
                        {"status", inside ? "inside" : (refused ? "refused" : "outside")}});
    if (inside) return;
    const std::string text = fmt::format(
        "{} = {} {} is outside the data {} was fitted to ({} to {} {})", quantity,
        FormatValue(value), r.unit, source_, FormatValue(r.min), FormatValue(r.max), r.unit);
    if (refused) {
      refusals_.push_back(fmt::format("{}, beyond the {:.0f} % margin ({} to {} {})", text,
                                      100.0 * kExtrapolationMargin, FormatValue(r.min - margin),
                                      FormatValue(r.max + margin), r.unit));
    } else {
      warnings_.push_back(text);
    }
    return;
  }
}

void ExtrapolationCheck::Finish(bool allow, nlohmann::json* out) const {
  if (!refusals_.empty() && !allow) {
    throw CommandError{refusals_.front() + "; pass --extrapolate to compute it anyway",
                       kExitBadInput};
  }
  if (ranges_.empty() && !source_.empty()) {
    std::fprintf(stderr,
                 "samara: warning: %s records no data_range (written by an older samara?): "
                 "extrapolation is not checked\n",
                 source_.c_str());
  }
  for (const std::string& w : warnings_) std::fprintf(stderr, "samara: warning: %s\n", w.c_str());
  for (const std::string& r : refusals_) {
    std::fprintf(stderr, "samara: warning: %s (--extrapolate)\n", r.c_str());
  }
  (*out)["extrapolation"] = {{"margin", kExtrapolationMargin},
                             {"data_range_known", !ranges_.empty()},
                             {"extrapolating", !warnings_.empty() || !refusals_.empty()},
                             {"checked", checked_}};
}

void ThrowIfFitError(const Status& status) {
  if (status.ok()) return;
  throw CommandError{status.message(), status.code() == StatusCode::kInternal
                                           ? kExitNotIdentified
                                           : kExitBadInput};
}

std::string FormatParameterTable(const std::vector<ParameterLine>& parameters) {
  std::vector<std::vector<std::string>> rows;
  for (const ParameterLine& p : parameters) {
    rows.push_back({p.name, FormatValue(p.value), FormatSe(p.se), p.unit});
  }
  return FormatTextTable({"parameter", "value", "SE", "unit"}, rows, {false, true, true, false});
}

void ResidualReport::Add(ResidualSeries series) { series_.push_back(std::move(series)); }

std::size_t ResidualReport::num_outliers() const {
  std::size_t n = 0;
  for (const ResidualSeries& s : series_) n += s.summary->outliers.size();
  return n;
}

void ResidualReport::AddToJson(nlohmann::json* json) const {
  nlohmann::json residuals = nlohmann::json::object();
  nlohmann::json sd = nlohmann::json::object();
  nlohmann::json outliers = nlohmann::json::array();
  for (const ResidualSeries& s : series_) {
    residuals[s.quantity] = s.summary->residuals;
    sd[s.quantity] = s.summary->sd;
    for (int index : s.summary->outliers) {
      outliers.push_back({{"line", s.lines.at(index)},
                          {"quantity", s.quantity},
                          {"residual", s.summary->residuals.at(index)},
                          {"sd", s.summary->sd}});
    }
  }
  (*json)["residuals"] = std::move(residuals);
  (*json)["residual_sd"] = std::move(sd);
  (*json)["outliers"] = std::move(outliers);
}

std::string ResidualReport::Summary() const {
  std::string text;
  for (const ResidualSeries& s : series_) {
    text += fmt::format("  RMSE {}: {} {} (n = {})\n", s.quantity, FormatSe(s.summary->rmse),
                        s.unit, s.summary->residuals.size());
  }
  if (num_outliers() == 0) {
    text += "  outliers (|residual| > 3 SD): none\n";
    return text;
  }
  text += "  outliers (|residual| > 3 SD), check these points:\n";
  for (const ResidualSeries& s : series_) {
    for (int index : s.summary->outliers) {
      const double r = s.summary->residuals.at(index);
      text += fmt::format("    {}:{}  {} residual {:+.3g} {} ({:.1f} SD)\n", source_,
                          s.lines.at(index), s.quantity, r, s.unit, std::abs(r) / s.summary->sd);
    }
  }
  return text;
}

}  // namespace samara::cli
