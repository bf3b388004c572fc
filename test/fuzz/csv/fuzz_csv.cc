// libFuzzer harness for the CSV table reader: any bytes must give a table
// or a Status, never a crash, and every column of a table must be readable
// with every check. What the writer writes from a parsed table must parse
// back to the same cells.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "lib/common/csv_reader.h"
#include "lib/common/csv_writer.h"
#include "test/fuzz/fuzz_check.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  samara::Result<samara::CsvTable> table = samara::CsvTable::Parse(text, "fuzz.csv");
  if (!table.ok()) {
    FUZZ_CHECK(!table.status().message().empty());
    return 0;
  }
  FUZZ_CHECK(table->num_rows() > 0);
  for (const std::string& name : table->header()) {
    for (auto checks : {samara::ColumnCheck::kNumber, samara::ColumnCheck::kFinite,
                        samara::ColumnCheck::kNonNegative, samara::ColumnCheck::kPositive}) {
      auto values = table->RequireColumn(name, checks);
      if (!values.ok()) {
        // Errors name the file (and the line and column where there is one).
        FUZZ_CHECK(values.status().message().rfind("fuzz.csv", 0) == 0);
        continue;
      }
      FUZZ_CHECK(values->size() == table->num_rows());
      // Each check keeps its promise on every value it let through.
      for (double v : *values) {
        if (checks != samara::ColumnCheck::kNumber) FUZZ_CHECK(std::isfinite(v));
        if (checks == samara::ColumnCheck::kNonNegative) FUZZ_CHECK(v >= 0.0);
        if (checks == samara::ColumnCheck::kPositive) FUZZ_CHECK(v > 0.0);
      }
    }
    (void)table->RequireStringColumn(name);
  }
  (void)table->RequireColumn("no such column");

  // Round trip: header names are trimmed on read and may be empty, so only
  // tables whose header survives unchanged are compared.
  bool all_named = true;
  for (const std::string& name : table->header()) all_named &= !name.empty();
  if (!all_named) return 0;
  samara::CsvWriter writer(table->header());
  for (std::size_t row = 0; row < table->num_rows(); ++row) {
    for (std::size_t column = 0; column < table->num_columns(); ++column) {
      writer.Add(table->cell(row, column));
    }
    writer.EndRow();
  }
  samara::Result<samara::CsvTable> again = samara::CsvTable::Parse(writer.text(), "again.csv");
  FUZZ_CHECK(again.ok());
  FUZZ_CHECK(again->header() == table->header());
  FUZZ_CHECK(again->num_rows() == table->num_rows());
  for (std::size_t row = 0; row < table->num_rows(); ++row) {
    for (std::size_t column = 0; column < table->num_columns(); ++column) {
      FUZZ_CHECK(again->cell(row, column) == table->cell(row, column));
    }
  }
  return 0;
}
