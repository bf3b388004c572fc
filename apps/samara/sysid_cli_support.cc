#include "apps/samara/sysid_cli_support.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "apps/samara/json_output.h"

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

void ThrowIfError(const Status& status) {
  if (!status.ok()) throw CommandError{status.message()};
}

Status WithSource(const Status& status, const std::string& source) {
  if (status.ok()) return status;
  return Status(status.code(), fmt::format("{}: {}", source, status.message()));
}

CsvTable ReadCsvOrThrow(const std::string& path) { return ValueOrThrow(CsvTable::ReadFile(path)); }

std::vector<double> ColumnOrThrow(const CsvTable& table, const char* name, ColumnCheck checks) {
  return ValueOrThrow(table.RequireColumn(name, checks));
}

void RequireRowsOrThrow(const CsvTable& table, std::size_t min_rows, const char* fit) {
  if (table.num_rows() < min_rows) {
    throw CommandError{fmt::format("{}: {} data row{}; {} needs at least {}", table.source(),
                                   table.num_rows(), table.num_rows() == 1 ? "" : "s", fit,
                                   min_rows)};
  }
}

void WriteJsonOrThrow(const std::string& path, const nlohmann::json& value) {
  if (path.empty()) return;
  ThrowIfError(WriteJsonFile(path, value));
}

double DegToRad(double degrees) { return degrees * std::numbers::pi / 180.0; }
double RadToDeg(double radians) { return radians * 180.0 / std::numbers::pi; }

std::string FormatTextTable(const std::vector<std::string>& header,
                            const std::vector<std::vector<std::string>>& rows,
                            const std::vector<bool>& right, const std::string& indent) {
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

std::string FormatValue(double value) { return fmt::format("{:.6g}", value); }
std::string FormatSe(double se) { return fmt::format("{:.3g}", se); }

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
