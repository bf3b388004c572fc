#include "lib/report/html_page.h"

#include <gtest/gtest.h>

#include "test/apps/sysid/cli_runner.h"

namespace samara::report {
namespace {

TEST(HtmlPageTest, EscapesEverythingItIsGiven) {
  HtmlPage page("C_T & C_Q <fit>");
  page.AddSources({"run \"3\".lcm"});
  page.AddParagraph("a < b");
  page.AddTable({"t", {"x (m)", "y's"}, {{"<1>", "2&3"}}});
  const std::string html = page.Render();
  EXPECT_NE(html.find("<title>C_T &amp; C_Q &lt;fit&gt;</title>"), std::string::npos);
  EXPECT_NE(html.find("<code>run &quot;3&quot;.lcm</code>"), std::string::npos);
  EXPECT_NE(html.find("<p>a &lt; b</p>"), std::string::npos);
  EXPECT_NE(html.find("<th>y&#39;s</th>"), std::string::npos);
  EXPECT_NE(html.find("<td>&lt;1&gt;</td><td class=\"num\">2&amp;3</td>"), std::string::npos);
  EXPECT_EQ(html.find("<fit>"), std::string::npos);
}

TEST(HtmlPageTest, EstimatesShowTheSeToTwoDigitsAndTheValueToTheSamePlace) {
  EXPECT_EQ(FormatEstimate(0.87123, 0.0112), "0.871 ± 0.011");
  EXPECT_EQ(FormatEstimate(1.69202, 0.0131), "1.692 ± 0.013");
  EXPECT_EQ(FormatEstimate(6.58e-4, 7e-6), "0.0006580 ± 0.0000070");
  EXPECT_EQ(FormatEstimate(6.23e-8, 4.7e-9), "6.23e-08 ± 4.7e-09");  // too small for fixed
  EXPECT_EQ(FormatEstimate(2.5, 0.0), "2.5");
  const Table t = EstimateTable("fit", {{"R_m", 0.87123, 0.0112, "Ω"}, {"k", 2.0, 0.0, ""}});
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.rows[0], (std::vector<std::string>{"R_m", "0.871 ± 0.011", "Ω"}));
  EXPECT_EQ(t.header[1], "value ± SE");
}

TEST(HtmlPageTest, FiguresAreLinkedByRelativePath) {
  HtmlPage page("p");
  page.AddFigure({"a.png", "a.svg", "a.dat", "a.gp"}, "Alpha along the span");
  const std::string html = page.Render();
  EXPECT_NE(html.find("<img src=\"a.png\""), std::string::npos);
  EXPECT_NE(html.find("<a href=\"a.svg\">"), std::string::npos);
  EXPECT_NE(html.find("<a href=\"a.dat\">data</a>"), std::string::npos);
  EXPECT_EQ(html.find("src=\"/"), std::string::npos);
}

TEST(HtmlPageTest, WritePageKeepsAnExistingPageUnlessTold) {
  samara::testing::TempDir dir;
  const std::string path = dir.File("report.html");
  ASSERT_TRUE(WritePage(HtmlPage("first"), path).ok());
  const Status again = WritePage(HtmlPage("second"), path);
  EXPECT_EQ(again.code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(samara::testing::ReadWholeFile(path).find("first"), std::string::npos);
  ASSERT_TRUE(WritePage(HtmlPage("second"), path, ExistingOutput::kReplace).ok());
  EXPECT_NE(samara::testing::ReadWholeFile(path).find("second"), std::string::npos);
}

}  // namespace
}  // namespace samara::report
