// Every table the CLI prints uses one number format per column (all fixed
// with one number of decimals, or all scientific with one number of
// digits) and units in its headers, and counts agree with their nouns.
#include <regex>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "test/apps/sysid/cli_runner.h"

namespace samara::testing {
namespace {

const std::string kData = SAMARA_DATASETS_DIR;

// The cells of a table line: fields separated by two or more spaces.
std::vector<std::string> Cells(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  int spaces = 0;
  for (char c : line) {
    if (c == ' ') {
      ++spaces;
      continue;
    }
    if (spaces >= 2 && !cell.empty()) {
      cells.push_back(cell);
      cell.clear();
    } else if (spaces == 1 && !cell.empty()) {
      cell += ' ';
    }
    spaces = 0;
    cell += c;
  }
  if (!cell.empty()) cells.push_back(cell);
  return cells;
}

// "fixed.3", "sci.5", "int", or "" for text.
std::string FormatOf(const std::string& cell) {
  static const std::regex fixed(R"([-+]?\d+\.(\d+))"), sci(R"([-+]?\d\.(\d+)e[-+]\d+)"),
      integer(R"([-+]?\d+)");
  std::smatch m;
  if (std::regex_match(cell, m, sci)) return "sci." + std::to_string(m[1].length());
  if (std::regex_match(cell, m, fixed)) return "fixed." + std::to_string(m[1].length());
  if (std::regex_match(cell, integer)) return "int";
  return "";
}

// Checks the table whose header line starts with `header_start`: every
// column's numbers share one format. Returns the header cells.
std::vector<std::string> CheckTable(const std::string& out, const std::string& header_start) {
  const std::vector<std::string> lines = Lines(out);
  size_t at = 0;
  while (at < lines.size() && lines[at].find(header_start) == std::string::npos) ++at;
  EXPECT_LT(at, lines.size()) << "no table headed '" << header_start << "' in\n" << out;
  if (at >= lines.size()) return {};
  const std::vector<std::string> header = Cells(lines[at]);
  std::vector<std::set<std::string>> formats(header.size());
  size_t rows = 0;
  for (size_t i = at + 1; i < lines.size(); ++i) {
    const std::vector<std::string> cells = Cells(lines[i]);
    if (cells.size() != header.size()) break;  // the table ended
    ++rows;
    for (size_t c = 0; c < cells.size(); ++c) {
      const std::string f = FormatOf(cells[c]);
      if (!f.empty()) formats[c].insert(f);
    }
  }
  EXPECT_GT(rows, 0u) << out;
  for (size_t c = 0; c < header.size(); ++c) {
    std::string seen;
    for (const std::string& f : formats[c]) seen += f + " ";
    EXPECT_LE(formats[c].size(), 1u) << "column '" << header[c] << "' mixes " << seen << "in\n"
                                     << out;
  }
  return header;
}

TEST(CliTablesTest, FitSummariesUseOneFormatPerColumn) {
  TempDir dir;
  const CliRun prop = RunCli(
      {"sysid", "prop", "--input", kData + "/sysid/propeller/database.csv", "--radius", "0.02"}, dir);
  ASSERT_EQ(prop.exit_code, 0) << prop.err;
  CheckTable(prop.out, "parameter");  // c1 ~ 6e-8 beside c2 ~ 0.5
  const CliRun ctcq = RunCli({"sysid", "ctcq", "--points", kData + "/sysid/wing/points.csv"}, dir);
  ASSERT_EQ(ctcq.exit_code, 0) << ctcq.err;
  CheckTable(ctcq.out, "config");
  EXPECT_NE(ctcq.out.find("(435 points, 29 configurations)"), std::string::npos) << ctcq.out;
  const CliRun motor = RunCli({"sysid", "motor", "--input", kData + "/sysid/motor/motor.csv"}, dir);
  ASSERT_EQ(motor.exit_code, 0) << motor.err;
  CheckTable(motor.out, "parameter");
}

TEST(CliTablesTest, OneConfigurationIsSingular) {
  TempDir dir;
  const std::string points = dir.Write(
      "P.csv", "config,wing,beta_deg,omega,thrust,torque\nA,w1,20,10,0.03,0.002\n"
               "A,w1,20,20,0.12,0.008\nA,w1,20,30,0.27,0.018\n");
  const CliRun run = RunCli({"sysid", "ctcq", "--points", points}, dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("(3 points, 1 configuration)"), std::string::npos) << run.out;
}

TEST(CliTablesTest, CalibrationMatrixHasOneUnitAndFormatPerColumn) {
  TempDir dir;
  const CliRun run = RunCli({"cal", kData + "/cal/FT99999.cal"}, dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const std::vector<std::string> force = CheckTable(run.out, "gauge 0 (N/V)");
  ASSERT_EQ(force.size(), 8u);
  for (size_t c = 1; c < 7; ++c) EXPECT_EQ(force[c], "gauge " + std::to_string(c - 1) + " (N/V)");
  EXPECT_EQ(force[7], "max (N)");
  const std::vector<std::string> torque = CheckTable(run.out, "gauge 0 (N·m/V)");
  ASSERT_EQ(torque.size(), 8u);
  EXPECT_EQ(torque[7], "max (N·m)");
}

TEST(CliTablesTest, ForwardModelTablesUseOneFormatPerColumn) {
  TempDir dir;
  const CliRun wing = RunCli({"model", "wing", "--geometry", kData + "/sysid/wing/geometry.csv",
                              "--wing", "w3", "--beta-deg", "20", "--cl0", "0.1", "--cl1", "1.7",
                              "--cd0", "0.04", "--cd1", "1.1"},
                             dir);
  ASSERT_EQ(wing.exit_code, 0) << wing.err;
  CheckTable(wing.out, "r (m)");
}

}  // namespace
}  // namespace samara::testing
