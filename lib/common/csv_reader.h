// CSV tables as the lab writes them: one header row, columns found by name
// (order and extra columns do not matter), `#` comment lines, blank lines,
// CRLF or LF line ends, RFC 4180 quoted fields, an optional UTF-8 BOM.
// Every error names the file, the line and the column:
//   motor.csv:12: column 'omega': 'abc' is not a number
//   motor.csv: missing column 'current' (found: u_m, omega)
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "lib/common/status.h"

namespace samara {

/// What a numeric column must satisfy; combine with `|`. Every numeric
/// column is checked to be a number; kFinite rejects nan/inf, kNonNegative
/// and kPositive imply kFinite.
enum class ColumnCheck : unsigned {
  kNumber = 0,
  kFinite = 1u << 0,
  kNonNegative = (1u << 1) | (1u << 0),
  kPositive = (1u << 2) | (1u << 0),
};
constexpr ColumnCheck operator|(ColumnCheck a, ColumnCheck b) {
  return static_cast<ColumnCheck>(static_cast<unsigned>(a) | static_cast<unsigned>(b));
}
constexpr bool HasCheck(ColumnCheck set, ColumnCheck check) {
  return (static_cast<unsigned>(set) & static_cast<unsigned>(check)) ==
         static_cast<unsigned>(check);
}

/// Parses one number the way the table does: optional surrounding blanks,
/// optional sign, decimal or scientific notation, `nan`/`inf` (any case).
/// Returns nullopt for anything else, including an empty string and a value
/// that overflows a double.
std::optional<double> ParseCsvNumber(std::string_view text);

/// A parsed CSV table: a header and rows of string cells, each row knowing
/// the source line it started on.
class CsvTable {
 public:
  /// Parses `text`; `source` names it in error messages (usually the path).
  /// Errors (INVALID_ARGUMENT): no header (empty or comment-only text), a
  /// header with no data rows, a row with more or fewer fields than the
  /// header, a duplicate column name, an unterminated or misplaced quote.
  static Result<CsvTable> Parse(std::string_view text, std::string source);
  /// Reads and parses `path`; a missing file is NOT_FOUND.
  static Result<CsvTable> ReadFile(const std::string& path);

  const std::string& source() const { return source_; }
  const std::vector<std::string>& header() const { return header_; }
  std::size_t num_rows() const { return rows_.size(); }
  std::size_t num_columns() const { return header_.size(); }
  /// 1-based line of the file on which data row `row` starts.
  int line(std::size_t row) const { return lines_[row]; }
  /// "file:line" of data row `row`, the prefix of every per-cell message.
  std::string Where(std::size_t row) const;
  const std::string& cell(std::size_t row, std::size_t column) const {
    return rows_[row][column];
  }

  bool HasColumn(std::string_view name) const { return ColumnIndex(name).has_value(); }
  std::optional<std::size_t> ColumnIndex(std::string_view name) const;

  /// The values of numeric column `name`, one per row, each checked.
  /// NOT_FOUND when the column is missing (the message lists the columns
  /// found); INVALID_ARGUMENT for an empty cell, a non-number or a
  /// non-finite value; OUT_OF_RANGE for a negative or non-positive value
  /// that the checks forbid.
  Result<std::vector<double>> RequireColumn(std::string_view name,
                                            ColumnCheck checks = ColumnCheck::kFinite) const;
  /// Like RequireColumn, but a missing column is nullopt, not an error.
  Result<std::optional<std::vector<double>>> OptionalColumn(
      std::string_view name, ColumnCheck checks = ColumnCheck::kFinite) const;
  /// A text column; every cell must be non-empty (after trimming blanks,
  /// which are removed).
  Result<std::vector<std::string>> RequireStringColumn(std::string_view name) const;

  /// The NOT_FOUND error RequireColumn gives for a missing column `name`.
  Status MissingColumnError(std::string_view name) const;
  /// "file:line: column 'name': message", for checks the caller makes
  /// across columns (e.g. a value that contradicts another column).
  Status CellError(StatusCode code, std::size_t row, std::string_view column,
                   std::string_view message) const;

 private:
  CsvTable() = default;

  std::string source_;
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
  std::vector<int> lines_;
};

}  // namespace samara
