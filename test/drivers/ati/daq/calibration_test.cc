#include "drivers/ati/daq/calibration.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "drivers/ati/common/units.h"
#include "drivers/ati/common/xml.h"

namespace samara::drivers::ati {
namespace {

const std::string kCalPath = std::string(SAMARA_DATASETS_DIR) + "/cal/FT99999.cal";

TEST(CalibrationTest, ReadsTheVersion11ExampleAndBuildsAtidaqsMatrix) {
  auto cal = LoadCalibrationFile(kCalPath);
  ASSERT_TRUE(cal.ok()) << cal.status().ToString();
  EXPECT_EQ(cal->serial, "FT99999");
  EXPECT_EQ(cal->body_style, "Nano25");
  EXPECT_EQ(cal->family, "DAQ");
  EXPECT_EQ(cal->cal_file_version, "1.1");
  EXPECT_EQ(cal->part_number, "SI-125-3");
  EXPECT_EQ(cal->force_units, "lbf");
  EXPECT_EQ(cal->torque_units, "lbf-in");
  EXPECT_EQ(cal->dist_units, "in");
  EXPECT_DOUBLE_EQ(cal->output_range_V, 20.0);
  EXPECT_TRUE(cal->hw_temp_comp);
  EXPECT_TRUE(cal->output_bipolar);
  EXPECT_FALSE(cal->cable_loss_detection);
  EXPECT_EQ(cal->matrix_source, "Axis");
  ASSERT_TRUE(cal->basic_matrix);
  // ATIDAQ's BasicMatrix: Axis values ÷ scale. Row Fx column 3 is -6.41930
  // with scale 1.63012; row Ty column 0 is 12.91442 with scale 3.35510.
  const Matrix6d& b = *cal->basic_matrix;
  EXPECT_DOUBLE_EQ(b(0, 3), -6.41930 / 1.63012);
  EXPECT_DOUBLE_EQ(b(4, 0), 12.91442 / 3.35510);
  // BasicTransform Dz = 0.3825 in, no rotation: by hand, the tool moments
  // are T − d × F, so Tx' = Tx + dz·Fy, Ty' = Ty − dz·Fx, and the forces and
  // Tz are unchanged (lbf·in from in × lbf, no unit factor).
  for (int j = 0; j < 6; ++j) {
    EXPECT_NEAR(cal->matrix_file_units(0, j), b(0, j), 1e-14);
    EXPECT_NEAR(cal->matrix_file_units(3, j), b(3, j) + 0.3825 * b(1, j), 1e-14) << j;
    EXPECT_NEAR(cal->matrix_file_units(4, j), b(4, j) - 0.3825 * b(0, j), 1e-14) << j;
    EXPECT_NEAR(cal->matrix_file_units(5, j), b(5, j), 1e-14);
    EXPECT_NEAR(cal->matrix(0, j), b(0, j) * kNewtonsPerLbf, 1e-13);
    EXPECT_NEAR(cal->matrix(5, j), b(5, j) * kNewtonMetresPerLbfIn, 1e-13);
  }
  ASSERT_TRUE(cal->user_axis_check);
  EXPECT_TRUE(cal->user_axis_check->agrees);
  EXPECT_LT(cal->user_axis_check->max_abs_diff, 5e-6);  // printed to 5 decimals
  EXPECT_DOUBLE_EQ(cal->max_si[2], 56 * kNewtonsPerLbf);
  EXPECT_DOUBLE_EQ(cal->max_si[5], 30 * kNewtonMetresPerLbfIn);
  EXPECT_DOUBLE_EQ(cal->basic_transform.displacement_m[2], 0.3825 * 0.0254);
  ASSERT_TRUE(cal->thermistor);
  EXPECT_DOUBLE_EQ(*cal->thermistor, 1.2034);
  ASSERT_TRUE(cal->bias_slope);
  EXPECT_DOUBLE_EQ((*cal->bias_slope)[0], -0.00521);
  EXPECT_TRUE(cal->temperature_compensation_available());
  EXPECT_EQ(cal->channel_count(), 7);
  Vector6d v = Vector6d::Zero();
  v[0] = 1.0;
  EXPECT_NEAR(cal->Apply(v)[2], b(2, 0) * kNewtonsPerLbf, 1e-12);
}

TEST(CalibrationTest, RotationsAndAngleUnitsFollowAtidaq) {
  // Rz = 90°: ATIDAQ's R maps the tool x axis onto the sensor's y, so the
  // tool's Fx row is the sensor's Fy row and its Fy row the sensor's −Fx.
  const std::string text =
      R"(<FTSensor Serial="R1"><Calibration ForceUnits="N" TorqueUnits="N-m" DistUnits="m" AngleUnits="rad">
    <Axis Name="Fx" values="1 0 0 0 0 0"/><Axis Name="Fy" values="0 2 0 0 0 0"/>
    <Axis Name="Fz" values="0 0 3 0 0 0"/><Axis Name="Tx" values="0 0 0 4 0 0"/>
    <Axis Name="Ty" values="0 0 0 0 5 0"/><Axis Name="Tz" values="0 0 0 0 0 6"/>
    <BasicTransform Rz="1.5707963267948966"/></Calibration></FTSensor>)";
  auto cal = ParseCalibration(text, "r.cal");
  ASSERT_TRUE(cal.ok()) << cal.status().ToString();
  EXPECT_NEAR(cal->basic_transform.rotation_deg[2], 90.0, 1e-12);
  EXPECT_NEAR(cal->matrix(0, 1), 2.0, 1e-12);
  EXPECT_NEAR(cal->matrix(1, 0), -1.0, 1e-12);
  EXPECT_NEAR(cal->matrix(3, 4), 5.0, 1e-12);
  EXPECT_NEAR(cal->matrix(4, 3), -4.0, 1e-12);
  EXPECT_NEAR(cal->matrix(5, 5), 6.0, 1e-12);
}

TEST(CalibrationTest, TemperatureCompensationIsAtidaqsTempComp) {
  // By hand, for BiasSlope 0.01, GainSlope 0.001 and T0 = 1.0 V: at
  // T = 2.0 V a gauge at 0.5 V reads (0.5 + 0.01·1) / (1 − 0.001·1)
  // = 0.51 / 0.999 = 0.510510510510…
  const std::string text =
      R"(<FTSensor Serial="T1"><Calibration ForceUnits="N" TorqueUnits="N-m" DistUnits="m">
    <Axis Name="Fx" values="1 0 0 0 0 0"/><Axis Name="Fy" values="0 1 0 0 0 0"/>
    <Axis Name="Fz" values="0 0 1 0 0 0"/><Axis Name="Tx" values="0 0 0 1 0 0"/>
    <Axis Name="Ty" values="0 0 0 0 1 0"/><Axis Name="Tz" values="0 0 0 0 0 1"/>
    <BiasSlope values="0.01 0.01 0.01 0.01 0.01 0.01"/>
    <GainSlope values="0.001 0 0 0 0 -0.002"/><Thermistor value="1.0"/></Calibration></FTSensor>)";
  auto cal = ParseCalibration(text, "t.cal");
  ASSERT_TRUE(cal.ok()) << cal.status().ToString();
  EXPECT_TRUE(cal->temperature_compensation_available());
  Vector6d v = Vector6d::Constant(0.5);
  const Vector6d c = cal->Compensate(v, 2.0);
  EXPECT_NEAR(c[0], 0.51 / 0.999, 1e-15);
  EXPECT_NEAR(c[1], 0.51, 1e-15);
  EXPECT_NEAR(c[5], 0.51 / 1.002, 1e-15);
  // At the calibration temperature nothing changes.
  EXPECT_TRUE(cal->Compensate(v, 1.0).isApprox(v, 1e-15));
}

// A minimal valid file with `replace` substituted for `what`.
std::string Variant(const std::string& what, const std::string& replace) {
  std::string base = R"(<?xml version="1.0"?>
<FTSensor Serial="FT1" BodyStyle="Nano17" Family="DAQ" NumGages="6">
  <Calibration PartNumber="SI-12-0.12" ForceUnits="N" TorqueUnits="N-mm" DistUnits="mm">
    <UserAxis Name="Fx" values="1 0 0 0 0 0" max="12"/>
    <UserAxis Name="Fy" values="0 1 0 0 0 0" max="12"/>
    <UserAxis Name="Fz" values="0 0 1 0 0 0" max="17"/>
    <UserAxis Name="Tx" values="0 0 0 1 0 0" max="120"/>
    <UserAxis Name="Ty" values="0 0 0 0 1 0" max="120"/>
    <UserAxis Name="Tz" values="0 0 0 0 0 1" max="120"/>
  </Calibration>
</FTSensor>
)";
  if (!what.empty()) {
    const size_t at = base.find(what);
    EXPECT_NE(at, std::string::npos) << what;
    base.replace(at, what.size(), replace);
  }
  return base;
}

TEST(CalibrationTest, SiUnitsAndAnyRowOrder) {
  auto cal = ParseCalibration(Variant("", ""), "n.cal");
  ASSERT_TRUE(cal.ok()) << cal.status().ToString();
  EXPECT_DOUBLE_EQ(cal->matrix(0, 0), 1.0);
  EXPECT_DOUBLE_EQ(cal->matrix(3, 3), 0.001);  // N·mm → N·m
  EXPECT_DOUBLE_EQ(cal->max_si[3], 0.12);
  EXPECT_EQ(cal->channel_count(), 6);
  // Rows are placed by Name, not by position.
  std::string swapped =
      Variant("Name=\"Fx\" values=\"1 0 0 0 0 0\"", "Name=\"Fy\" values=\"1 0 0 0 0 0\"");
  const size_t second = swapped.find("Name=\"Fy\" values=\"0 1");
  swapped.replace(second, 9, "Name=\"Fx\"");
  auto s = ParseCalibration(swapped, "s.cal");
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_DOUBLE_EQ(s->matrix(1, 0), 1.0);
  EXPECT_DOUBLE_EQ(s->matrix(0, 1), 1.0);
}

TEST(CalibrationTest, MalformedFilesNameTheLine) {
  struct Case {
    std::string what, replace, where, message;
  };
  const Case cases[] = {
      {"values=\"0 0 1 0 0 0\"", "values=\"0 0 1 0 0\"", "bad.cal:6:5", "has 5 numbers"},
      {"values=\"0 0 0 1 0 0\"", "values=\"0 0 0 x 0 0\"", "bad.cal:7:5", "number 4"},
      {"values=\"0 0 0 0 1 0\"", "values=\"0 0 0 0 1 0 0\"", "bad.cal:8:5", "more than 6"},
      {"ForceUnits=\"N\"", "ForceUnits=\"stone\"", "bad.cal:3:3", "stone"},
      {"TorqueUnits=\"N-mm\" ", "", "bad.cal:3:3", "TorqueUnits"},
      {"Name=\"Tz\"", "Name=\"Tq\"", "bad.cal:9:5", "Tq"},
      {"Name=\"Tz\"", "Name=\"Fx\"", "bad.cal:9:5", "twice"},
      {"    <UserAxis Name=\"Ty\" values=\"0 0 0 0 1 0\" max=\"120\"/>\n", "", "bad.cal:3:3",
       "no <UserAxis Name=\"Ty\">"},
      {"max=\"17\"", "max=\"17kg\"", "bad.cal:6:5", "max"},
      {"NumGages=\"6\"", "NumGages=\"8\"", "bad.cal:2:1", "NumGages"},
      {"Serial=\"FT1\" ", "", "bad.cal:2:1", "Serial"},
      {"</Calibration>", "</Calibratio>", "bad.cal:10:5", "do not match"},
      {"values=\"1 0 0 0 0 0\"", "values=\"nan 0 0 0 0 0\"", "bad.cal:4:5", "finite"},
      // Finite but absurd (found by fuzz_ati_cal_v10): every force would be
      // infinite, or a rated load beyond any transducer.
      {"values=\"0 1 0 0 0 0\"", "values=\"0 1e300 0 0 0 0\"", "bad.cal:5:5",
       "row Fy, gauge 2: 1e+300 N per volt is beyond ±1e+06"},
      {"values=\"0 0 0 0 0 1\"", "values=\"0 0 0 0 0 2e9\"", "bad.cal:9:5",
       "row Tz, gauge 6: 2e+06 N·m per volt"},
      {"max=\"17\"", "max=\"1e308\"", "bad.cal:6:5", "a rated load of 1e+308 N is beyond ±1e+07 N"},
  };
  for (const auto& c : cases) {
    auto cal = ParseCalibration(Variant(c.what, c.replace), "bad.cal");
    ASSERT_FALSE(cal.ok()) << c.replace;
    EXPECT_EQ(cal.status().code(), StatusCode::kInvalidArgument);
    EXPECT_NE(cal.status().message().find(c.where), std::string::npos)
        << c.replace << " -> " << cal.status().message();
    EXPECT_NE(cal.status().message().find(c.message), std::string::npos)
        << c.replace << " -> " << cal.status().message();
  }
  auto root = ParseCalibration("<?xml version='1.0'?>\n<Sensor Serial='x'/>", "root.cal");
  EXPECT_NE(root.status().message().find("root.cal:2:1: <Sensor>: root element must be <FTSensor>"),
            std::string::npos)
      << root.status().message();
  EXPECT_EQ(LoadCalibrationFile("/nonexistent/x.cal").status().code(), StatusCode::kNotFound);
}

std::string ReadExample() {
  std::ifstream in(kCalPath);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Axis Fx, gauge 1 of FT99999.cal is written "0.04925" (line 11). Every
// token a strict reader does not take whole is refused, naming that line;
// a reader that strips a '+' and goes on reads "+-0.04925" as -0.04925.
TEST(CalibrationTest, AGaugeValueThatIsNotANumberIsRefusedWithItsLine) {
  const std::string example = ReadExample();
  const std::string good = "values=\"  0.04925  -0.02873";
  ASSERT_NE(example.find(good), std::string::npos);
  const char* bad_tokens[] = {"+-0.04925", "-+0.04925", "++0.04925", "1.2.3", "1e999", "-1e999",
                              "nan",       "inf",       "-inf",      "0.04925x", "0.04925,",
                              "0x1p3",     "+",         "-",          "."};
  for (const char* token : bad_tokens) {
    std::string text = example;
    text.replace(text.find(good), good.size(), fmt::format("values=\"  {}  -0.02873", token));
    auto cal = ParseCalibration(text, "FT99999-bad.cal");
    ASSERT_FALSE(cal.ok()) << token << " was read; Fx gauge 1 = " << cal->matrix(0, 0);
    EXPECT_EQ(cal.status().code(), StatusCode::kInvalidArgument) << token;
    EXPECT_NE(cal.status().message().find("FT99999-bad.cal:11:"), std::string::npos)
        << token << " -> " << cal.status().message();
    EXPECT_NE(cal.status().message().find(fmt::format("'{}' is not a finite number", token)),
              std::string::npos)
        << token << " -> " << cal.status().message();
  }
  // An empty attribute, and an empty value among the scalars.
  std::string empty = example;
  empty.replace(empty.find("scale=\"1.63012\""), 15, "scale=\"\"");
  auto cal = ParseCalibration(empty, "empty.cal");
  ASSERT_FALSE(cal.ok());
  EXPECT_NE(cal.status().message().find("empty.cal:11:"), std::string::npos)
      << cal.status().message();
  EXPECT_NE(cal.status().message().find("'' is not a finite number"), std::string::npos)
      << cal.status().message();
  std::string thermistor = example;
  thermistor.replace(thermistor.find("value=\"1.2034\""), 14, "value=\"+-1.2034\"");
  cal = ParseCalibration(thermistor, "t.cal");
  ASSERT_FALSE(cal.ok());
  EXPECT_NE(cal.status().message().find("t.cal:26:"), std::string::npos) << cal.status().message();
}

TEST(CalibrationTest, WhatAStrictReaderTakesReadsAsBefore) {
  // A leading '+', exponents and surrounding space read as they always did,
  // and the example's matrix is unchanged by spelling its numbers so.
  for (const auto& [text, value] : std::vector<std::pair<std::string, double>>{
           {"+0.5", 0.5}, {"+.5", 0.5}, {"-0.5", -0.5}, {" 1e-3 ", 1e-3}, {"2E2", 200.0},
           {"\t7\n", 7.0}, {"-0", 0.0}, {"12.", 12.0}}) {
    auto v = ParseXmlNumber(text);
    ASSERT_TRUE(v.ok()) << text << ": " << v.status().ToString();
    EXPECT_EQ(*v, value) << text;
  }
  const std::string example = ReadExample();
  auto before = ParseCalibration(example, "FT99999.cal");
  ASSERT_TRUE(before.ok()) << before.status().ToString();
  std::string respelled = example;
  respelled.replace(respelled.find("  0.04925  -0.02873"), 19, " +0.04925  -2.873e-2");
  auto after = ParseCalibration(respelled, "FT99999.cal");
  ASSERT_TRUE(after.ok()) << after.status().ToString();
  EXPECT_EQ(after->matrix, before->matrix);
  EXPECT_EQ(*after->basic_matrix, *before->basic_matrix);
}

}  // namespace
}  // namespace samara::drivers::ati
