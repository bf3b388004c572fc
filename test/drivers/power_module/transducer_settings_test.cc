#include "drivers/power_module/transducer_settings.h"

#include <gtest/gtest.h>

namespace samara::power_module {
namespace {

TEST(TransducerSettingsTest, DefaultsToTheLemGhs10Sme) {
  Result<CurrentTransducer> t = CurrentTransducerFromToml(toml::table{}, "daq.current");
  ASSERT_TRUE(t.ok()) << t.status().ToString();
  EXPECT_DOUBLE_EQ(t->sensitivity_V_per_A, 0.080);
  EXPECT_DOUBLE_EQ(t->offset_V, 2.5);
  EXPECT_DOUBLE_EQ(t->range_A, 25.0);
  // 1.8 A, the largest current of the paper's motor identification.
  EXPECT_NEAR(*t->CurrentFromVolts(2.5 + 1.8 * 0.080), 1.8, 1e-12);
}

TEST(TransducerSettingsTest, PresetsAndOverrides) {
  Result<CurrentTransducer> t = CurrentTransducerFromToml(
      toml::table{{"preset", "acs712_20a"}, {"offset_V", 2.497}}, "power.current");
  ASSERT_TRUE(t.ok()) << t.status().ToString();
  EXPECT_DOUBLE_EQ(t->sensitivity_V_per_A, 0.100);
  EXPECT_DOUBLE_EQ(t->offset_V, 2.497);
  EXPECT_NEAR(*t->CurrentFromVolts(2.597), 1.0, 1e-12);
  EXPECT_EQ(t->CurrentFromVolts(4.6).status().code(), StatusCode::kOutOfRange);
  Result<CurrentTransducer> custom = CurrentTransducerFromToml(
      toml::table{{"sensitivity_V_per_A", 0.04}, {"range_A", 50}}, "x");
  ASSERT_TRUE(custom.ok());
  EXPECT_NEAR(*custom->CurrentFromVolts(3.3), 20.0, 1e-12);
}

TEST(TransducerSettingsTest, RejectsBadSettings) {
  auto code = [](const toml::table& t) {
    return CurrentTransducerFromToml(t, "daq").status().code();
  };
  EXPECT_EQ(code(toml::table{{"preset", "hall"}}), StatusCode::kInvalidArgument);
  EXPECT_EQ(code(toml::table{{"sensitivity", 0.08}}), StatusCode::kInvalidArgument);
  EXPECT_EQ(code(toml::table{{"sensitivity_V_per_A", 0.0}}), StatusCode::kInvalidArgument);
  EXPECT_EQ(code(toml::table{{"range_A", -1.0}}), StatusCode::kInvalidArgument);
  EXPECT_EQ(code(toml::table{{"offset_V", "2.5"}}), StatusCode::kInvalidArgument);
  Result<CurrentTransducer> r =
      CurrentTransducerFromToml(toml::table{{"gain", 1.0}}, "daq.current");
  EXPECT_NE(r.status().message().find("daq.current.gain: unknown key"), std::string::npos)
      << r.status().message();
}

}  // namespace
}  // namespace samara::power_module
