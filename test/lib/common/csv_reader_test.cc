#include "lib/common/csv_reader.h"

#include <cmath>
#include <string>

#include <gtest/gtest.h>

namespace samara {
namespace {

CsvTable ParseOk(std::string_view text) {
  Result<CsvTable> table = CsvTable::Parse(text, "t.csv");
  EXPECT_TRUE(table.ok()) << table.status().ToString();
  return std::move(table).value();
}

Status ParseError(std::string_view text) {
  Result<CsvTable> table = CsvTable::Parse(text, "t.csv");
  EXPECT_FALSE(table.ok());
  return table.ok() ? Status::Ok() : table.status();
}

TEST(CsvReaderTest, FindsColumnsByNameWhateverTheirOrder) {
  const CsvTable table = ParseOk("omega,extra,u_m\n1.5,x,2\n3,y,-4e-1\n");
  ASSERT_EQ(table.num_rows(), 2u);
  const auto u = table.RequireColumn("u_m");
  ASSERT_TRUE(u.ok());
  EXPECT_EQ(*u, (std::vector<double>{2.0, -0.4}));
  const auto omega = table.RequireColumn("omega", ColumnCheck::kPositive);
  ASSERT_TRUE(omega.ok());
  EXPECT_EQ(*omega, (std::vector<double>{1.5, 3.0}));
  EXPECT_EQ(table.line(0), 2);
  EXPECT_EQ(table.Where(1), "t.csv:3");
}

TEST(CsvReaderTest, SkipsCommentsBlankLinesAndBomAndAcceptsCrlf) {
  const CsvTable table = ParseOk(
      "\xEF\xBB\xBF# made by hand\r\n"
      "\r\n"
      "a, b \r\n"
      "  # a comment between rows\r\n"
      "1,2\r\n"
      "\r\n"
      "3,4");  // no final line end
  EXPECT_EQ(table.header(), (std::vector<std::string>{"a", "b"}));
  ASSERT_EQ(table.num_rows(), 2u);
  EXPECT_EQ(table.line(0), 5);
  EXPECT_EQ(table.line(1), 7);
  EXPECT_EQ(*table.RequireColumn("b"), (std::vector<double>{2, 4}));
}

TEST(CsvReaderTest, ReadsRfc4180QuotedFields) {
  const CsvTable table = ParseOk(
      "name,\"value\"\n"
      "\"comma, inside\",1\n"
      "\"say \"\"hi\"\"\",2\n"
      "\"two\nlines\",3\n"
      "\"\",4\n"
      "  \"padded\"  ,5\n");
  ASSERT_EQ(table.num_rows(), 5u);
  EXPECT_EQ(table.cell(0, 0), "comma, inside");
  EXPECT_EQ(table.cell(1, 0), "say \"hi\"");
  EXPECT_EQ(table.cell(2, 0), "two\nlines");
  EXPECT_EQ(table.cell(3, 0), "");
  EXPECT_EQ(table.cell(4, 0), "padded");
  // The row after the two-line field starts on line 6, not 5.
  EXPECT_EQ(table.line(3), 6);
  EXPECT_EQ(*table.RequireColumn("value"), (std::vector<double>{1, 2, 3, 4, 5}));
}

TEST(CsvReaderTest, ParsesNumbersStrictly) {
  EXPECT_EQ(ParseCsvNumber(" 1.25e2 "), 125.0);
  EXPECT_EQ(ParseCsvNumber("+3"), 3.0);
  EXPECT_EQ(ParseCsvNumber("-.5"), -0.5);
  EXPECT_TRUE(std::isnan(*ParseCsvNumber("nan")));
  EXPECT_TRUE(std::isinf(*ParseCsvNumber("-inf")));
  EXPECT_FALSE(ParseCsvNumber(""));
  EXPECT_FALSE(ParseCsvNumber("abc"));
  EXPECT_FALSE(ParseCsvNumber("1.5x"));
  EXPECT_FALSE(ParseCsvNumber("1,5"));
  EXPECT_FALSE(ParseCsvNumber("0x10"));
  EXPECT_FALSE(ParseCsvNumber("++1"));
  EXPECT_FALSE(ParseCsvNumber("1e999"));
}

TEST(CsvReaderTest, NamesFileLineAndColumnOfABadValue) {
  const CsvTable table = ParseOk("u_m,omega\n1,2\n# note\n1,abc\n");
  const auto omega = table.RequireColumn("omega");
  ASSERT_FALSE(omega.ok());
  EXPECT_EQ(omega.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(omega.status().message(), "t.csv:4: column 'omega': 'abc' is not a number");
}

TEST(CsvReaderTest, RejectsEmptyAndNonFiniteCellsWhenAsked) {
  const CsvTable table = ParseOk("a,b,c\n1, ,nan\n");
  EXPECT_EQ(table.RequireColumn("b").status().message(), "t.csv:2: column 'b': empty value");
  const auto c = table.RequireColumn("c");
  EXPECT_EQ(c.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(c.status().message(), "t.csv:2: column 'c': 'nan' is not a finite number");
  // Without kFinite a NaN is a number like any other.
  const auto any = table.RequireColumn("c", ColumnCheck::kNumber);
  ASSERT_TRUE(any.ok());
  EXPECT_TRUE(std::isnan((*any)[0]));
  const auto big = ParseOk("x\n1e400\n").RequireColumn("x");
  EXPECT_EQ(big.status().code(), StatusCode::kOutOfRange);
  EXPECT_EQ(big.status().message(), "t.csv:2: column 'x': '1e400' is out of the range of a double");
}

TEST(CsvReaderTest, ChecksSignsAsOutOfRange) {
  const CsvTable table = ParseOk("v,w\n0,1\n-1,0\n");
  EXPECT_TRUE(table.RequireColumn("w", ColumnCheck::kNonNegative).ok());
  const auto positive = table.RequireColumn("w", ColumnCheck::kPositive);
  EXPECT_EQ(positive.status().code(), StatusCode::kOutOfRange);
  EXPECT_EQ(positive.status().message(), "t.csv:3: column 'w': '0' must be positive");
  const auto non_negative = table.RequireColumn("v", ColumnCheck::kNonNegative);
  EXPECT_EQ(non_negative.status().message(), "t.csv:3: column 'v': '-1' must not be negative");
  EXPECT_TRUE(HasCheck(ColumnCheck::kPositive, ColumnCheck::kFinite));
  EXPECT_FALSE(HasCheck(ColumnCheck::kFinite, ColumnCheck::kPositive));
}

TEST(CsvReaderTest, MissingColumnListsTheColumnsFound) {
  const CsvTable table = ParseOk("u_m,omega\n1,2\n");
  const auto current = table.RequireColumn("current");
  EXPECT_EQ(current.status().code(), StatusCode::kNotFound);
  EXPECT_EQ(current.status().message(), "t.csv: missing column 'current' (found: u_m, omega)");
  EXPECT_EQ(table.RequireStringColumn("wing").status().code(), StatusCode::kNotFound);
}

TEST(CsvReaderTest, OptionalColumnIsAbsentOrChecked) {
  const CsvTable table = ParseOk("a,b\n1,2\n3,x\n");
  const auto missing = table.OptionalColumn("torque");
  ASSERT_TRUE(missing.ok());
  EXPECT_FALSE(missing->has_value());
  const auto present = table.OptionalColumn("a");
  ASSERT_TRUE(present.ok());
  EXPECT_EQ(**present, (std::vector<double>{1, 3}));
  EXPECT_EQ(table.OptionalColumn("b").status().message(),
            "t.csv:3: column 'b': 'x' is not a number");
}

TEST(CsvReaderTest, StringColumnsAreTrimmedAndNonEmpty) {
  const CsvTable table = ParseOk("wing,r\n A ,1\n\"B, long\",2\n");
  EXPECT_EQ(*table.RequireStringColumn("wing"), (std::vector<std::string>{"A", "B, long"}));
  const CsvTable blank = ParseOk("wing,r\nA,1\n  ,2\n");
  EXPECT_EQ(blank.RequireStringColumn("wing").status().message(),
            "t.csv:3: column 'wing': empty value");
}

TEST(CsvReaderTest, RejectsStructuralErrors) {
  EXPECT_EQ(ParseError("").message(), "t.csv: empty file (no header row)");
  EXPECT_EQ(ParseError("# only\n\n  \n").message(), "t.csv: empty file (no header row)");
  EXPECT_EQ(ParseError("# c\na,b\n\n").message(), "t.csv: no data rows after the header (line 2)");
  EXPECT_EQ(ParseError("a,b\n1,2\n3\n").message(), "t.csv:3: 1 field, but the header (line 1) has 2");
  EXPECT_EQ(ParseError("a,b\n1,2,3\n").message(), "t.csv:2: 3 fields, but the header (line 1) has 2");
  EXPECT_EQ(ParseError("a,b,a\n1,2,3\n").message(), "t.csv:1: duplicate column 'a' in the header");
  EXPECT_EQ(ParseError("a,b\n1,\"open\n2,3\n").message(),
            "t.csv:2: a quoted field is never closed (missing '\"')");
  EXPECT_EQ(ParseError("a,b\n1,ab\"c\n").message(),
            "t.csv:2: field 2: a quote inside an unquoted field (quote the whole field and "
            "double the inner quotes)");
  EXPECT_EQ(ParseError("a,b\n\"x\"y,1\n").message(),
            "t.csv:2: field 1: text after the closing quote of a quoted field");
  for (const char* bad : {"", "a\n", "a,b\n1,2,3\n"}) {
    EXPECT_EQ(CsvTable::Parse(bad, "t.csv").status().code(), StatusCode::kInvalidArgument) << bad;
  }
}

TEST(CsvReaderTest, OldMacLineEndsCountAsLines) {
  const CsvTable table = ParseOk("a,b\r1,2\r\r3,4\r");
  ASSERT_EQ(table.num_rows(), 2u);
  EXPECT_EQ(table.line(0), 2);
  EXPECT_EQ(table.line(1), 4);
}

TEST(CsvReaderTest, ErrorMessagesShowAShortPrintableCell) {
  const CsvTable table = ParseOk("x\n\"" + std::string(60, 'z') + "\"\n\"a\tb\nc\"\n");
  EXPECT_EQ(table.RequireColumn("x").status().message(),
            "t.csv:2: column 'x': '" + std::string(40, 'z') + "...' is not a number");
  const auto one = ParseOk("x\n\"a\tb\nc\"\n").RequireColumn("x");
  EXPECT_EQ(one.status().message(), "t.csv:2: column 'x': 'a?b?c' is not a number");
}

TEST(CsvReaderTest, CellErrorFormatsLikeTheBuiltInChecks) {
  const CsvTable table = ParseOk("a\n1\n2\n");
  const Status status = table.CellError(StatusCode::kOutOfRange, 1, "a", "too large");
  EXPECT_EQ(status.code(), StatusCode::kOutOfRange);
  EXPECT_EQ(status.message(), "t.csv:3: column 'a': too large");
}

TEST(CsvReaderTest, ReadFileReportsAMissingFile) {
  const auto table = CsvTable::ReadFile("/nonexistent/dir/motor.csv");
  EXPECT_EQ(table.status().code(), StatusCode::kNotFound);
  EXPECT_EQ(table.status().message(), "/nonexistent/dir/motor.csv: no such file");
}

}  // namespace
}  // namespace samara
