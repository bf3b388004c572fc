#include "lib/common/csv_writer.h"

#include <cassert>
#include <cmath>

#include <fmt/format.h>

#include "lib/common/file_io.h"

namespace samara {

std::string FormatCsvDouble(double value) { return FormatCsvDouble(value, 17); }

std::string FormatCsvDouble(double value, int significant_digits) {
  assert(significant_digits >= 1 && significant_digits <= 17);
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  return fmt::format("{:.{}g}", value, significant_digits);
}

std::string QuoteCsvField(std::string_view field) {
  const bool needs_quotes =
      field.find_first_of(",\"\r\n") != std::string_view::npos ||
      (!field.empty() && (field.front() == ' ' || field.front() == '\t' || field.back() == ' ' ||
                          field.back() == '\t' || field.front() == '#')) ||
      // A field that starts the file with a BOM would lose it to the reader.
      field.substr(0, 3) == "\xEF\xBB\xBF";
  if (!needs_quotes) return std::string(field);
  std::string quoted = "\"";
  for (char c : field) {
    if (c == '"') quoted += '"';
    quoted += c;
  }
  quoted += '"';
  return quoted;
}

CsvWriter::CsvWriter(std::vector<std::string> header, std::string_view leading_comment)
    : num_columns_(header.size()) {
  assert(!header.empty());
  if (!leading_comment.empty()) AddComment(leading_comment);
  for (const std::string& name : header) Add(name);
  // The header is not a data row.
  EndRow();
  num_rows_ = 0;
}

void CsvWriter::AddComment(std::string_view text) {
  assert(fields_in_row_ == 0 && "a comment cannot interrupt a row");
  std::size_t start = 0;
  for (;;) {
    const std::size_t end = text.find('\n', start);
    std::string_view line = text.substr(start, end == std::string_view::npos ? end : end - start);
    text_ += line.empty() ? "#\n" : fmt::format("# {}\n", line);
    if (end == std::string_view::npos) break;
    start = end + 1;
  }
}

void CsvWriter::AddField(std::string_view already_formatted) {
  if (fields_in_row_ > 0) row_ += ',';
  row_ += already_formatted;
  ++fields_in_row_;
}

CsvWriter& CsvWriter::Add(std::string_view text) {
  AddField(QuoteCsvField(text));
  return *this;
}
CsvWriter& CsvWriter::Add(double value) {
  AddField(FormatCsvDouble(value));
  return *this;
}
CsvWriter& CsvWriter::Add(double value, int significant_digits) {
  AddField(FormatCsvDouble(value, significant_digits));
  return *this;
}
CsvWriter& CsvWriter::Add(int value) {
  AddField(fmt::format("{}", value));
  return *this;
}
CsvWriter& CsvWriter::Add(long value) {
  AddField(fmt::format("{}", value));
  return *this;
}
CsvWriter& CsvWriter::Add(long long value) {
  AddField(fmt::format("{}", value));
  return *this;
}
CsvWriter& CsvWriter::Add(unsigned long value) {
  AddField(fmt::format("{}", value));
  return *this;
}

void CsvWriter::EndRow() {
  assert(fields_in_row_ == num_columns_ && "a CSV row needs one field per header column");
  // A single empty field would read back as a blank line, which the reader
  // skips; quote it so the row survives.
  if (num_columns_ == 1 && row_.empty()) row_ = "\"\"";
  text_ += row_;
  text_ += '\n';
  row_.clear();
  fields_in_row_ = 0;
  ++num_rows_;
}

Status CsvWriter::WriteFile(const std::string& path) const {
  return WriteFileAtomically(path, text_);
}

Status CsvWriter::WriteFile(const std::string& path, ExistingOutput existing) const {
  return WriteOutputFile(path, text_, existing);
}

}  // namespace samara
