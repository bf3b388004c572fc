#include "lib/common/csv_writer.h"

#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "lib/common/csv_reader.h"

namespace samara {
namespace {

TEST(CsvWriterTest, DoublesRoundTripExactly) {
  // 2000 doubles over many magnitudes, drawn with a fixed seed.
  std::mt19937_64 rng(20261213);
  std::uniform_real_distribution<double> mantissa(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-300, 300);
  for (int i = 0; i < 2000; ++i) {
    const double value = std::ldexp(mantissa(rng), exponent(rng));
    EXPECT_EQ(*ParseCsvNumber(FormatCsvDouble(value)), value) << FormatCsvDouble(value);
  }
  for (double value : {0.1, -0.0, 1.0 / 3.0, std::numeric_limits<double>::denorm_min(),
                       std::numeric_limits<double>::max(), 6.58e-4}) {
    EXPECT_EQ(*ParseCsvNumber(FormatCsvDouble(value)), value);
  }
  EXPECT_EQ(FormatCsvDouble(0.1), "0.10000000000000001");
  EXPECT_EQ(FormatCsvDouble(0.062912345, 4), "0.06291");
  EXPECT_EQ(FormatCsvDouble(std::nan("")), "nan");
  EXPECT_EQ(FormatCsvDouble(-HUGE_VAL), "-inf");
}

TEST(CsvWriterTest, QuotesOnlyWhenNeeded) {
  EXPECT_EQ(QuoteCsvField("plain"), "plain");
  EXPECT_EQ(QuoteCsvField(""), "");
  EXPECT_EQ(QuoteCsvField("a,b"), "\"a,b\"");
  EXPECT_EQ(QuoteCsvField("say \"hi\""), "\"say \"\"hi\"\"\"");
  EXPECT_EQ(QuoteCsvField("two\nlines"), "\"two\nlines\"");
  EXPECT_EQ(QuoteCsvField(" padded"), "\" padded\"");
  EXPECT_EQ(QuoteCsvField("#not a comment"), "\"#not a comment\"");
}

TEST(CsvWriterTest, WhatItWritesReadsBackTheSame) {
  CsvWriter writer({"config", "wing", "C_T", "n"});
  writer.AddComment("made by a test\n\nsecond line");
  const std::vector<std::string> names = {"A-1", "wing, \"big\"", "#3", " x ", "multi\nline"};
  for (std::size_t i = 0; i < names.size(); ++i) {
    writer.Add(names[i]).Add(names[i]).Add(1.0 / (i + 3.0)).Add(static_cast<int>(i));
    writer.EndRow();
  }
  EXPECT_EQ(writer.num_rows(), names.size());
  const auto table = CsvTable::Parse(writer.text(), "w.csv");
  ASSERT_TRUE(table.ok()) << table.status().ToString();
  ASSERT_EQ(table->num_rows(), names.size());
  for (std::size_t i = 0; i < names.size(); ++i) {
    EXPECT_EQ(table->cell(i, 1), names[i]);
    EXPECT_EQ((*table->RequireColumn("C_T"))[i], 1.0 / (i + 3.0));
  }
  EXPECT_EQ(writer.text().substr(0, 40), "config,wing,C_T,n\n# made by a test\n#\n# s");
}

TEST(CsvWriterTest, ASingleEmptyFieldSurvives) {
  CsvWriter writer({"name"});
  writer.Add("");
  writer.EndRow();
  const auto table = CsvTable::Parse(writer.text(), "w.csv");
  ASSERT_TRUE(table.ok());
  EXPECT_EQ(table->num_rows(), 1u);
}

}  // namespace
}  // namespace samara

namespace samara {
namespace {

TEST(CsvWriterTest, LeadingCommentGoesAboveTheHeader) {
  CsvWriter writer({"a", "b"}, "made by a test\nseed 7");
  writer.Add(1.5).Add("x");
  writer.EndRow();
  EXPECT_EQ(writer.text(), "# made by a test\n# seed 7\na,b\n1.5,x\n");
  const auto table = CsvTable::Parse(writer.text(), "w.csv");
  ASSERT_TRUE(table.ok());
  EXPECT_EQ(table->header(), (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(table->line(0), 4);
}

}  // namespace
}  // namespace samara
