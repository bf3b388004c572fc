#include "lib/common/csv_reader.h"

#include <charconv>
#include <cmath>
#include <unordered_set>

#include <fmt/format.h>

#include "lib/common/file_io.h"

namespace samara {
namespace {

bool IsBlank(char c) { return c == ' ' || c == '\t'; }

std::string_view Trim(std::string_view s) {
  while (!s.empty() && IsBlank(s.front())) s.remove_prefix(1);
  while (!s.empty() && IsBlank(s.back())) s.remove_suffix(1);
  return s;
}

// A cell as it may appear inside an error message: short, one line.
std::string Quoted(std::string_view cell) {
  std::string shown;
  for (char c : cell.substr(0, 40)) {
    shown += (static_cast<unsigned char>(c) < 0x20) ? '?' : c;
  }
  if (cell.size() > 40) shown += "...";
  return "'" + shown + "'";
}

enum class NumberParse { kOk, kNotANumber, kOverflow };

NumberParse ParseNumber(std::string_view text, double* value) {
  text = Trim(text);
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  // from_chars accepts neither a leading '+' nor one after the '+' we ate.
  if (text.empty() || text.front() == '+') return NumberParse::kNotANumber;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, *value);
  if (ptr != end) return NumberParse::kNotANumber;
  if (ec == std::errc::result_out_of_range) return NumberParse::kOverflow;
  if (ec != std::errc()) return NumberParse::kNotANumber;
  return NumberParse::kOk;
}

// Splits `text` into records of fields. Each record remembers the line it
// started on; blank lines and lines whose first non-blank is '#' are
// skipped when they start a record (inside a quoted field they are data).
class Tokenizer {
 public:
  Tokenizer(std::string_view text, const std::string& source) : text_(text), source_(source) {
    if (text_.substr(0, 3) == "\xEF\xBB\xBF") text_.remove_prefix(3);
  }

  // False at the end of the text; an error leaves `status` non-OK.
  bool Next(std::vector<std::string>* fields, int* line, Status* status) {
    SkipIgnoredLines();
    if (pos_ >= text_.size()) return false;
    *line = line_;
    fields->clear();
    for (;;) {
      std::string field;
      std::size_t start = pos_;
      while (pos_ < text_.size() && IsBlank(text_[pos_])) ++pos_;
      if (pos_ < text_.size() && text_[pos_] == '"') {
        if (!ReadQuoted(&field, status)) return true;
        while (pos_ < text_.size() && IsBlank(text_[pos_])) ++pos_;
        if (pos_ < text_.size() && !IsFieldEnd(text_[pos_])) {
          *status = InvalidArgumentError(fmt::format(
              "{}:{}: field {}: text after the closing quote of a quoted field", source_, line_,
              fields->size() + 1));
          return true;
        }
      } else {
        pos_ = start;
        while (pos_ < text_.size() && !IsFieldEnd(text_[pos_])) {
          if (text_[pos_] == '"') {
            *status = InvalidArgumentError(fmt::format(
                "{}:{}: field {}: a quote inside an unquoted field (quote the whole field and "
                "double the inner quotes)",
                source_, line_, fields->size() + 1));
            return true;
          }
          ++pos_;
        }
        field.assign(text_.substr(start, pos_ - start));
      }
      fields->push_back(std::move(field));
      if (pos_ >= text_.size()) return true;
      if (text_[pos_] == ',') {
        ++pos_;
        continue;
      }
      ConsumeLineEnd();
      return true;
    }
  }

 private:
  static bool IsFieldEnd(char c) { return c == ',' || c == '\n' || c == '\r'; }

  void ConsumeLineEnd() {
    if (text_[pos_] == '\r' && pos_ + 1 < text_.size() && text_[pos_ + 1] == '\n') ++pos_;
    ++pos_;
    ++line_;
  }

  void SkipIgnoredLines() {
    while (pos_ < text_.size()) {
      std::size_t p = pos_;
      while (p < text_.size() && IsBlank(text_[p])) ++p;
      if (p < text_.size() && text_[p] == '#') {
        while (p < text_.size() && text_[p] != '\n' && text_[p] != '\r') ++p;
      }
      if (p >= text_.size()) {
        pos_ = p;
        return;
      }
      if (text_[p] != '\n' && text_[p] != '\r') return;
      pos_ = p;
      ConsumeLineEnd();
    }
  }

  // At an opening quote: reads to the closing quote, un-doubling "" and
  // counting the line ends inside.
  bool ReadQuoted(std::string* field, Status* status) {
    const int open_line = line_;
    ++pos_;
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (c == '"') {
        if (pos_ + 1 < text_.size() && text_[pos_ + 1] == '"') {
          field->push_back('"');
          pos_ += 2;
          continue;
        }
        ++pos_;
        return true;
      }
      if (c == '\n' || (c == '\r' && !(pos_ + 1 < text_.size() && text_[pos_ + 1] == '\n'))) {
        ++line_;
      }
      field->push_back(c);
      ++pos_;
    }
    *status = InvalidArgumentError(
        fmt::format("{}:{}: a quoted field is never closed (missing '\"')", source_, open_line));
    return false;
  }

  std::string_view text_;
  const std::string& source_;
  std::size_t pos_ = 0;
  int line_ = 1;
};

}  // namespace

std::optional<double> ParseCsvNumber(std::string_view text) {
  double value = 0.0;
  if (ParseNumber(text, &value) != NumberParse::kOk) return std::nullopt;
  return value;
}

Result<CsvTable> CsvTable::Parse(std::string_view text, std::string source) {
  CsvTable table;
  table.source_ = std::move(source);
  Tokenizer tokenizer(text, table.source_);
  std::vector<std::string> fields;
  int line = 0;
  Status status;
  if (!tokenizer.Next(&fields, &line, &status)) {
    return InvalidArgumentError(fmt::format("{}: empty file (no header row)", table.source_));
  }
  if (!status.ok()) return status;
  const int header_line = line;
  std::unordered_set<std::string> seen;
  for (const std::string& name : fields) {
    std::string trimmed(Trim(name));
    if (!trimmed.empty() && !seen.insert(trimmed).second) {
      return InvalidArgumentError(
          fmt::format("{}:{}: duplicate column '{}' in the header", table.source_, line, trimmed));
    }
    table.header_.push_back(std::move(trimmed));
  }
  while (tokenizer.Next(&fields, &line, &status)) {
    if (!status.ok()) return status;
    if (fields.size() != table.header_.size()) {
      return InvalidArgumentError(fmt::format("{}:{}: {} field{}, but the header (line {}) has {}",
                                              table.source_, line, fields.size(),
                                              fields.size() == 1 ? "" : "s", header_line,
                                              table.header_.size()));
    }
    table.rows_.push_back(fields);
    table.lines_.push_back(line);
  }
  if (table.rows_.empty()) {
    return InvalidArgumentError(
        fmt::format("{}: no data rows after the header (line {})", table.source_, header_line));
  }
  return table;
}

Result<CsvTable> CsvTable::ReadFile(const std::string& path) {
  Result<std::string> text = ReadFileToString(path);
  if (!text.ok()) return text.status();
  return Parse(*text, path);
}

std::string CsvTable::Where(std::size_t row) const {
  return fmt::format("{}:{}", source_, lines_[row]);
}

std::optional<std::size_t> CsvTable::ColumnIndex(std::string_view name) const {
  for (std::size_t i = 0; i < header_.size(); ++i) {
    if (header_[i] == name) return i;
  }
  return std::nullopt;
}

Status CsvTable::MissingColumnError(std::string_view name) const {
  std::string found;
  for (const std::string& column : header_) {
    if (column.empty()) continue;
    if (!found.empty()) found += ", ";
    found += column;
  }
  return NotFoundError(fmt::format("{}: missing column '{}' (found: {})", source_, name,
                                   found.empty() ? "no named columns" : found));
}

Status CsvTable::CellError(StatusCode code, std::size_t row, std::string_view column,
                           std::string_view message) const {
  return Status(code, fmt::format("{}: column '{}': {}", Where(row), column, message));
}

Result<std::vector<double>> CsvTable::RequireColumn(std::string_view name,
                                                    ColumnCheck checks) const {
  const std::optional<std::size_t> index = ColumnIndex(name);
  if (!index) return MissingColumnError(name);
  std::vector<double> values;
  values.reserve(rows_.size());
  for (std::size_t row = 0; row < rows_.size(); ++row) {
    const std::string& cell = rows_[row][*index];
    double value = 0.0;
    switch (ParseNumber(cell, &value)) {
      case NumberParse::kOk:
        break;
      case NumberParse::kNotANumber:
        if (Trim(cell).empty()) {
          return CellError(StatusCode::kInvalidArgument, row, name, "empty value");
        }
        return CellError(StatusCode::kInvalidArgument, row, name,
                         Quoted(cell) + " is not a number");
      case NumberParse::kOverflow:
        return CellError(StatusCode::kOutOfRange, row, name,
                         Quoted(Trim(cell)) + " is out of the range of a double");
    }
    if (HasCheck(checks, ColumnCheck::kFinite) && !std::isfinite(value)) {
      return CellError(StatusCode::kInvalidArgument, row, name,
                       Quoted(Trim(cell)) + " is not a finite number");
    }
    if (HasCheck(checks, ColumnCheck::kPositive) && !(value > 0.0)) {
      return CellError(StatusCode::kOutOfRange, row, name,
                       fmt::format("{} must be positive", Quoted(Trim(cell))));
    }
    if (HasCheck(checks, ColumnCheck::kNonNegative) && value < 0.0) {
      return CellError(StatusCode::kOutOfRange, row, name,
                       fmt::format("{} must not be negative", Quoted(Trim(cell))));
    }
    values.push_back(value);
  }
  return values;
}

Result<std::optional<std::vector<double>>> CsvTable::OptionalColumn(std::string_view name,
                                                                    ColumnCheck checks) const {
  if (!HasColumn(name)) return std::optional<std::vector<double>>();
  Result<std::vector<double>> values = RequireColumn(name, checks);
  if (!values.ok()) return values.status();
  return std::optional<std::vector<double>>(std::move(values).value());
}

Result<std::vector<std::string>> CsvTable::RequireStringColumn(std::string_view name) const {
  const std::optional<std::size_t> index = ColumnIndex(name);
  if (!index) return MissingColumnError(name);
  std::vector<std::string> values;
  values.reserve(rows_.size());
  for (std::size_t row = 0; row < rows_.size(); ++row) {
    const std::string_view cell = Trim(rows_[row][*index]);
    if (cell.empty()) return CellError(StatusCode::kInvalidArgument, row, name, "empty value");
    values.emplace_back(cell);
  }
  return values;
}

}  // namespace samara
