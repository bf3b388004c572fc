// CSV output for `--out` files, exported tables and shipped datasets:
// doubles round-trip exact (17 significant digits, like printf's %.17g),
// strings quoted per RFC 4180 only when they need it, LF line ends.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "lib/common/file_io.h"
#include "lib/common/status.h"

namespace samara {

/// `value` with 17 significant digits ("%.17g"): parsing it back gives the
/// same double. nan and inf are written as "nan", "inf", "-inf".
std::string FormatCsvDouble(double value);

/// `value` with `significant_digits` (1–17) significant digits, for data
/// whose resolution is known (a dataset rounded to its instrument).
std::string FormatCsvDouble(double value, int significant_digits);

/// `field` as a CSV field: unchanged unless it holds a comma, a quote, a
/// line end, leading/trailing blanks, a leading '#' or a BOM; then in quotes with
/// inner quotes doubled (RFC 4180).
std::string QuoteCsvField(std::string_view field);

/// Builds a CSV text row by row. The header fixes the number of fields; a
/// row with another count is a programming error (asserted).
class CsvWriter {
 public:
  /// `leading_comment`, when given, goes above the header as `# ` lines
  /// (where a reader of the file looks first).
  explicit CsvWriter(std::vector<std::string> header, std::string_view leading_comment = {});

  /// A `# text` line (one per line of `text`); the reader skips these.
  void AddComment(std::string_view text);

  CsvWriter& Add(std::string_view text);
  CsvWriter& Add(const char* text) { return Add(std::string_view(text)); }
  CsvWriter& Add(const std::string& text) { return Add(std::string_view(text)); }
  CsvWriter& Add(double value);
  CsvWriter& Add(double value, int significant_digits);
  CsvWriter& Add(int value);
  CsvWriter& Add(long value);
  CsvWriter& Add(long long value);
  CsvWriter& Add(unsigned long value);
  /// Ends the current row; asserts it has as many fields as the header.
  void EndRow();

  std::size_t num_columns() const { return num_columns_; }
  std::size_t num_rows() const { return num_rows_; }
  /// The text so far (complete rows only).
  const std::string& text() const { return text_; }
  /// Writes text() to `path` atomically (see WriteFileAtomically).
  Status WriteFile(const std::string& path) const;
  /// Writes text() as a new output (see WriteOutputFile): with kRefuse an
  /// existing file is never replaced.
  Status WriteFile(const std::string& path, ExistingOutput existing) const;

 private:
  void AddField(std::string_view already_formatted);

  std::size_t num_columns_ = 0;
  std::size_t num_rows_ = 0;
  std::size_t fields_in_row_ = 0;
  std::string row_;
  std::string text_;
};

}  // namespace samara
