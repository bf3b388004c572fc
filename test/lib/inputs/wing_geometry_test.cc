// The wing-geometry loader: wings in order of first appearance with the
// line of their first station, and each refusal with its message.
#include "lib/inputs/wing_geometry.h"

#include <string>

#include <gtest/gtest.h>

#include "test/lib/inputs/test_files.h"

namespace samara::inputs {
namespace {

using testing::Refusal;
using testing::Table;
using testing::TempDir;

TEST(LoadWingGeometryTest, GivesEachWingWithTheLineOfItsFirstStation) {
  const auto table = LoadWingGeometry(
      Table("wing,r,chord\n# the paper's w2\nw2,0.03,0.05\nw2,0.1,0.07\nw2,0.2,0.08\n\n"
            "w1,0.03,0.04\nw1,0.18,0.09\n",
            "W.csv"));
  ASSERT_TRUE(table.ok()) << table.status().message();
  EXPECT_EQ(table->source, "W.csv");
  ASSERT_EQ(table->wings.size(), 2u);
  EXPECT_EQ(table->wings[0].geometry.name(), "w2");
  EXPECT_EQ(table->wings[0].first_line, 3);
  EXPECT_DOUBLE_EQ(table->wings[0].geometry.r_root_m(), 0.03);
  EXPECT_DOUBLE_EQ(table->wings[0].geometry.r_tip_m(), 0.2);
  EXPECT_EQ(table->wings[1].first_line, 7);
  EXPECT_EQ(table->Names(), "w2, w1");
  ASSERT_NE(table->Find("w1"), nullptr);
  EXPECT_DOUBLE_EQ(table->Find("w1")->geometry.r_tip_m(), 0.18);
  EXPECT_EQ(table->Find("w9"), nullptr);
  ASSERT_EQ(table->Geometries().size(), 2u);
  EXPECT_EQ(table->Geometries()[1].name(), "w1");
}

TEST(LoadWingGeometryTest, RefusesEachBadInputWithItsMessage) {
  struct Case {
    std::string text;
    std::string message;
  };
  const Case cases[] = {
      {"wing,r\nw1,0.03\n", "W.csv: missing column 'chord' (found: wing, r)"},
      {"wing,r,chord\nw1,0.03,0.04\nw1,0.18,-0.09\n",
       "W.csv:3: column 'chord': '-0.09' must not be negative"},
      {"wing,r,chord\nw1,0.03,0.04\nw1,tip,0.09\n", "W.csv:3: column 'r': 'tip' is not a number"},
      {"wing,r,chord\nw1,0.03,0.04\nw1,nan,0.09\n",
       "W.csv:3: column 'r': 'nan' is not a finite number"},
      {"wing,r,chord\nw1,0.03,0.04\nw1,1e308,0.09\n",
       "W.csv:3: column 'r': 1e+308 m is outside the plausible range 0 to 10 m"},
      {"wing,r,chord\nw1,0.03,1e308\nw1,0.18,0.09\n",
       "W.csv:2: column 'chord': 1e+308 m is outside the plausible range 0 to 10 m"},
      // Both columns are numbers before either range is checked.
      {"wing,r,chord\nw1,1e308,0.04\nw1,0.18,x\n", "W.csv:3: column 'chord': 'x' is not a number"},
      {"wing,r,chord\nw1,0.03,0.04\nw1,0.18,0.09\nw1,0.1,0.05\n",
       "W.csv:4: column 'r': 0.1 m is not beyond the previous station (0.18 m) of wing 'w1'; list "
       "stations root to tip"},
      {"wing,r,chord\nw1,0.03,0.04\n",
       "W.csv:2: column 'wing': wing 'w1' has 1 station; it needs at least 2 (root and tip)"},
      {"wing,r,chord\nw1,0.03,0.04\nw1,0.1,0.05\nw2,0.03,0.05\nw2,0.1,0.05\n# back\nw1,0.18,0.09\n",
       "W.csv:7: column 'wing': stations of wing 'w1' resume after another wing's (they started on "
       "line 2); keep each wing's stations together, root to tip"},
      {"wing,r,chord\n,0.03,0.04\n", "W.csv:2: column 'wing': empty value"},
  };
  for (const Case& c : cases) {
    EXPECT_EQ(Refusal(LoadWingGeometry(Table(c.text, "W.csv"))), c.message) << c.text;
  }
}

TEST(LoadWingGeometryTest, RefusesAWingWithNoChordNamingItsFirstLine) {
  EXPECT_EQ(Refusal(LoadWingGeometry(Table("wing,r,chord\n\nw1,0.03,0\nw1,0.18,0\n", "W.csv"))),
            "W.csv:3: wing 'w1': zero chord");
}

TEST(LoadWingGeometryTest, FromAFile) {
  TempDir dir;
  EXPECT_EQ(Refusal(LoadWingGeometry(dir.File("W.csv"))), dir.File("W.csv") + ": no such file");
  EXPECT_EQ(Refusal(LoadWingGeometry(dir.Write("H.csv", "wing,r,chord\n"))),
            dir.File("H.csv") + ": no data rows after the header (line 1)");
  const auto table =
      LoadWingGeometry(dir.Write("W.csv", "wing,r,chord\nw1,0.03,0.04\nw1,0.18,0.09\n"));
  ASSERT_TRUE(table.ok()) << table.status().message();
  EXPECT_EQ(table->source, dir.File("W.csv"));
}

}  // namespace
}  // namespace samara::inputs
