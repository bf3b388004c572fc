#include "lib/logio/lcm_schema.h"

#include <cmath>
#include <filesystem>
#include <limits>

#include <gtest/gtest.h>

#include "samara/device_status_t.hpp"
#include "samara/force_torque_t.hpp"
#include "samara/log_info_t.hpp"
#include "samara/logger_status_t.hpp"
#include "samara/power_t.hpp"
#include "samara/run_marker_t.hpp"
#include "samara/session_info_t.hpp"
#include "samara/supply_command_t.hpp"
#include "samara/supply_state_t.hpp"
#include "samara/tachometer_t.hpp"
#include "samara/turntable_command_t.hpp"
#include "samara/turntable_state_t.hpp"
#include "samara_test/outer_t.hpp"
#include "samara_test/no_utime_t.hpp"
#include "test/lib/logio/test_util.h"

namespace samara::logio {
namespace {

LcmTypeRegistry TestTypes() {
  auto parsed = ParseLcmSource(testing::ReadText(SAMARA_TEST_LCM_FILE), "samara_test_types.lcm");
  EXPECT_TRUE(parsed.ok()) << parsed.status().ToString();
  LcmTypeRegistry r;
  if (parsed.ok()) EXPECT_TRUE(r.Add(*parsed).ok());
  return r;
}

template <typename Msg>
std::vector<uint8_t> Encode(const Msg& m) {
  std::vector<uint8_t> out(static_cast<size_t>(m.getEncodedSize()));
  EXPECT_EQ(m.encode(out.data(), 0, static_cast<int>(out.size())), static_cast<int>(out.size()));
  return out;
}

TEST(LcmSchemaTest, FingerprintsMatchLcmGenForEverySamaraType) {
  const LcmTypeRegistry& t = SamaraTypes();
  EXPECT_EQ(t.TypeNames().size(), 12u);
  auto fp = [&](const char* n) { return static_cast<int64_t>(t.Fingerprint(n)); };
  EXPECT_EQ(fp("samara.device_status_t"), samara::device_status_t::getHash());
  EXPECT_EQ(fp("samara.force_torque_t"), samara::force_torque_t::getHash());
  EXPECT_EQ(fp("samara.log_info_t"), samara::log_info_t::getHash());
  EXPECT_EQ(fp("samara.logger_status_t"), samara::logger_status_t::getHash());
  EXPECT_EQ(fp("samara.power_t"), samara::power_t::getHash());
  EXPECT_EQ(fp("samara.run_marker_t"), samara::run_marker_t::getHash());
  EXPECT_EQ(fp("samara.session_info_t"), samara::session_info_t::getHash());
  EXPECT_EQ(fp("samara.supply_command_t"), samara::supply_command_t::getHash());
  EXPECT_EQ(fp("samara.supply_state_t"), samara::supply_state_t::getHash());
  EXPECT_EQ(fp("samara.tachometer_t"), samara::tachometer_t::getHash());
  EXPECT_EQ(fp("samara.turntable_command_t"), samara::turntable_command_t::getHash());
  EXPECT_EQ(fp("samara.turntable_state_t"), samara::turntable_state_t::getHash());
  // Every .lcm file in lcmtypes/ is embedded (a new type is picked up).
  size_t files = 0;
  for (const auto& f : std::filesystem::directory_iterator(SAMARA_LCMTYPES_DIR)) {
    files += f.path().extension() == ".lcm";
  }
  EXPECT_EQ(files, t.TypeNames().size());
}

TEST(LcmSchemaTest, FingerprintsMatchLcmGenForNestedTypes) {
  LcmTypeRegistry r = TestTypes();
  EXPECT_EQ(static_cast<int64_t>(r.Fingerprint("samara_test.inner_t")), samara_test::inner_t::getHash());
  EXPECT_EQ(static_cast<int64_t>(r.Fingerprint("samara_test.outer_t")), samara_test::outer_t::getHash());
  EXPECT_EQ(static_cast<int64_t>(r.Fingerprint("samara_test.no_utime_t")), samara_test::no_utime_t::getHash());
  const LcmStruct* outer = r.Find("samara_test.outer_t");
  ASSERT_NE(outer, nullptr);
  ASSERT_EQ(outer->constants.size(), 3u);
  EXPECT_EQ(outer->constants[1].name, "OTHER");
  EXPECT_EQ(outer->constants[1].value, "-3");
  EXPECT_EQ(r.FindByFingerprint(r.Fingerprint("samara_test.outer_t")), outer);
}

TEST(LcmSchemaTest, DecodesNestedAndMultiDimensionalArrays) {
  LcmTypeRegistry r = TestTypes();
  samara_test::outer_t m{};
  m.utime = -42;
  m.one.a = -32768;
  m.one.b[0] = 0.1f;
  m.one.b[1] = std::numeric_limits<float>::denorm_min();
  m.one.label = "comma, \"quoted\"\nline";
  m.n = 2;
  m.many.resize(2);
  m.many[1].a = 7;
  m.many[1].label = "x";
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 3; ++j) m.grid[i][j] = 0.1 * (i * 3 + j) + 1e-300;
  m.m = 1;
  m.blob = {{255, 0}};
  m.flags[0] = true;
  m.k = 2;
  m.ragged = {{1, -2}, {2147483647, -2147483647 - 1}};
  m.names[0] = "";
  m.names[1] = "b";
  m.big = std::numeric_limits<int64_t>::min();
  std::vector<uint8_t> bytes = Encode(m);
  auto v = DecodeMessage(r, *r.Find("samara_test.outer_t"), bytes.data(), bytes.size());
  ASSERT_TRUE(v.ok()) << v.status().ToString();
  const auto& c = v->children;
  ASSERT_EQ(c.size(), 12u);
  EXPECT_EQ(c[0].text, "-42");
  EXPECT_EQ(c[1].children[0].text, "-32768");
  EXPECT_EQ(std::strtof(c[1].children[1].children[0].text.c_str(), nullptr), 0.1f);
  EXPECT_EQ(std::strtof(c[1].children[1].children[1].text.c_str(), nullptr),
            std::numeric_limits<float>::denorm_min());
  EXPECT_EQ(c[1].children[2].text, "\"comma, \"\"quoted\"\"\nline\"");
  ASSERT_EQ(c[3].children.size(), 2u);
  EXPECT_EQ(c[3].children[1].children[0].text, "7");
  ASSERT_EQ(c[4].children.size(), 2u);
  EXPECT_EQ(std::strtod(c[4].children[1].children[2].text.c_str(), nullptr), m.grid[1][2]);
  EXPECT_EQ(c[6].children[0].children[0].text, "255");
  EXPECT_EQ(c[7].children[0].text, "1");
  EXPECT_EQ(c[7].children[1].text, "0");
  EXPECT_EQ(c[9].children[1].children[1].text, "-2147483648");
  EXPECT_EQ(c[10].children[0].text, "");
  EXPECT_EQ(c[11].text, "-9223372036854775808");
}

TEST(LcmSchemaTest, TruncatedOrForeignMessagesAreDataLoss) {
  LcmTypeRegistry r = TestTypes();
  samara_test::outer_t m{};
  m.n = 1;
  m.many.resize(1);
  std::vector<uint8_t> bytes = Encode(m);
  const LcmStruct& t = *r.Find("samara_test.outer_t");
  for (size_t n = 0; n < bytes.size(); ++n) {
    auto v = DecodeMessage(r, t, bytes.data(), n);
    ASSERT_FALSE(v.ok()) << n;
    EXPECT_EQ(v.status().code(), StatusCode::kDataLoss);
  }
  EXPECT_TRUE(DecodeMessage(r, t, bytes.data(), bytes.size()).ok());
  std::vector<uint8_t> other = bytes;
  other[3] ^= 1;
  EXPECT_FALSE(DecodeMessage(r, t, other.data(), other.size()).ok());
  // A negative variable size.
  samara_test::outer_t neg{};
  std::vector<uint8_t> nb = Encode(neg);
  // n follows utime (8) and inner_t one (2 + 8 + 4 + 1) after the hash (8).
  nb[8 + 8 + 15] = 0xFF;
  EXPECT_FALSE(DecodeMessage(r, t, nb.data(), nb.size()).ok());
}

TEST(LcmSchemaTest, ParseErrorsNameLineAndColumn) {
  struct Case {
    const char* text;
    const char* where;
  };
  const Case cases[] = {
      {"struct a { int32_t x }", "1:22"},
      {"package p;\nstruct a {\n  double v[n];\n}", "3:12"},
      {"struct a { foo_t x; }", ""},
      {"struct a { int32_t x; int32_t x; }", "1:31"},
      {"struct a { int32_t x; /* open", "1:23"},
      {"", "1:1"},
      {"struct a { double x[-1]; }", "1:21"},
      {"struct a { int32_t x; \x01 }", "1:23"},
      {"struct a { const string S = 1; }", "1:18"},
  };
  for (const Case& c : cases) {
    auto parsed = ParseLcmSource(c.text, "t.lcm");
    if (!parsed.ok()) {
      EXPECT_EQ(parsed.status().code(), StatusCode::kInvalidArgument) << c.text;
      EXPECT_NE(parsed.status().message().find(std::string("t.lcm:") + c.where), std::string::npos)
          << c.text << " -> " << parsed.status().message();
      continue;
    }
    // Parses, but the registry must refuse it (unknown member type).
    LcmTypeRegistry r;
    EXPECT_FALSE(r.Add(*parsed).ok()) << c.text;
  }
}

TEST(LcmSchemaTest, RegistryRejectsDuplicatesAndRecursion) {
  auto a = ParseLcmSource("package p; struct a { int8_t x; }", "a.lcm");
  ASSERT_TRUE(a.ok());
  LcmTypeRegistry r;
  ASSERT_TRUE(r.Add(*a).ok());
  EXPECT_FALSE(r.Add(*a).ok());
  auto rec = ParseLcmSource("package p; struct b { c y; } struct c { b z; }", "rec.lcm");
  ASSERT_TRUE(rec.ok());
  LcmTypeRegistry r2;
  EXPECT_FALSE(r2.Add(*rec).ok());
}

TEST(LcmSchemaTest, CsvQuoteFollowsRfc4180) {
  EXPECT_EQ(CsvQuote("plain"), "plain");
  EXPECT_EQ(CsvQuote("a,b"), "\"a,b\"");
  EXPECT_EQ(CsvQuote("say \"hi\""), "\"say \"\"hi\"\"\"");
  EXPECT_EQ(CsvQuote("two\nlines"), "\"two\nlines\"");
  EXPECT_EQ(CsvQuote("cr\r"), "\"cr\r\"");
}

}  // namespace
}  // namespace samara::logio
