// Helpers of the lib/inputs tests: tables from text, files in a private
// temporary folder, and the message of a refusal.
#pragma once

#include <stdlib.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include <gtest/gtest.h>

#include "lib/common/csv_reader.h"
#include "lib/common/status.h"

namespace samara::inputs::testing {

/// `text` parsed as the CSV file `source`; fails the test when it does not parse.
inline CsvTable Table(std::string_view text, const std::string& source = "P.csv") {
  Result<CsvTable> table = CsvTable::Parse(text, source);
  if (!table.ok()) {
    ADD_FAILURE() << table.status().message();
    return std::move(CsvTable::Parse("x\n0\n", source)).value();
  }
  return std::move(table).value();
}

/// The message of a refusal ("" and a test failure when `result` loaded).
template <typename T>
std::string Refusal(const Result<T>& result) {
  if (result.ok()) {
    ADD_FAILURE() << "loaded, expected a refusal";
    return "";
  }
  return result.status().message();
}

/// A private temporary folder, removed with what it holds.
class TempDir {
 public:
  TempDir() {
    std::string pattern =
        (std::filesystem::temp_directory_path() / "samara_inputs_XXXXXX").string();
    path_ = ::mkdtemp(pattern.data()) != nullptr ? pattern : "";
  }
  ~TempDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  /// Writes `contents` to `name` in the folder; returns its path.
  std::string Write(const std::string& name, std::string_view contents) const {
    const std::string file = path_ + "/" + name;
    std::ofstream(file, std::ios::binary) << contents;
    return file;
  }
  std::string File(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

}  // namespace samara::inputs::testing
