#include "drivers/common/backend_settings.h"

#include <gtest/gtest.h>

#include <memory>
#include <vector>

namespace samara::drivers {
namespace {

// The [devices.d] table of a rig file, with its source positions (which a
// copy of the table would not keep: the parsed documents stay alive).
const toml::table& Rig(std::string_view text) {
  static std::vector<std::unique_ptr<toml::table>> documents;
  documents.push_back(
      std::make_unique<toml::table>(toml::parse(text, std::string_view("rig.toml"))));
  return *(*documents.back())["devices"]["d"].as_table();
}

TEST(BackendSettingsTest, ReadsKeysFromTheUriOrTheTable) {
  const toml::table& t =
      Rig("[devices.d]\nkind = \"turntable\"\ngear_ratio = 2.5\nuse_checksum = true\n");
  auto s = BackendSettings::Parse("odrive:///dev/ttyACM0?axis=1", t,
                                  {"axis", "gear_ratio", "use_checksum"});
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ(s->scheme(), "odrive");
  EXPECT_EQ(*s->DevicePath(), "/dev/ttyACM0");
  EXPECT_EQ(*s->Int("axis", 0, 0, 1), 1);
  EXPECT_DOUBLE_EQ(*s->Double("gear_ratio", 1.0), 2.5);
  EXPECT_TRUE(*s->Bool("use_checksum", false));
  EXPECT_TRUE(s->ExpectScheme({"odrive"}).ok());
  EXPECT_FALSE(s->ExpectScheme({"gpd3303"}).ok());
  // An out-of-range value names the URI it came from.
  auto two = BackendSettings::Parse("odrive:///dev/ttyACM0?axis=2", t,
                                    {"axis", "gear_ratio", "use_checksum"});
  ASSERT_TRUE(two.ok());
  Result<int64_t> axis = two->Int("axis", 0, 0, 1);
  ASSERT_FALSE(axis.ok());
  EXPECT_NE(axis.status().message().find("odrive:///dev/ttyACM0?axis=2"), std::string::npos)
      << axis.status().message();
}

TEST(BackendSettingsTest, TyposAndConflictsAreErrorsWithTheirPosition) {
  const toml::table& t = Rig("[devices.d]\ngear_ratoi = 2.5\n");
  auto typo = BackendSettings::Parse("odrive:///dev/ttyACM0", t, {"gear_ratio"});
  ASSERT_FALSE(typo.ok());
  EXPECT_NE(typo.status().message().find("rig.toml:2:"), std::string::npos)
      << typo.status().message();
  EXPECT_NE(typo.status().message().find("unknown settings key 'gear_ratoi'"), std::string::npos);

  auto query = BackendSettings::Parse("odrive:///dev/ttyACM0?bud=9600", toml::table{}, {"baud"});
  ASSERT_FALSE(query.ok());
  EXPECT_NE(query.status().message().find("unknown option 'bud'"), std::string::npos);

  const toml::table& both = Rig("[devices.d]\nbaud = 9600\n");
  auto conflict = BackendSettings::Parse("gpd3303:///dev/ttyUSB0?baud=115200", both, {"baud"});
  ASSERT_FALSE(conflict.ok());
  EXPECT_NE(conflict.status().message().find("another value"), std::string::npos);
  EXPECT_TRUE(BackendSettings::Parse("gpd3303:///dev/ttyUSB0?baud=9600", both, {"baud"}).ok());
}

TEST(BackendSettingsTest, RuntimeKeysAreLeftToTheRuntime) {
  const toml::table t = Rig(
      "[devices.d]\nkind = \"supply\"\nuri = \"x\"\npublish_rate_Hz = 5\nsensor_timeout_s = 1\n");
  EXPECT_TRUE(BackendSettings::Parse("gpd3303:///dev/ttyUSB0", t, {"baud"}).ok());
}

}  // namespace
}  // namespace samara::drivers
