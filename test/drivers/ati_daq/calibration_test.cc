#include "drivers/ati_daq/calibration.h"

#include <string>

#include <gtest/gtest.h>

#include "drivers/ati_daq/units.h"

namespace samara::drivers::ati {
namespace {

const std::string kCalPath = std::string(SAMARA_DATASETS_DIR) + "/cal/FT99999.cal";

TEST(CalibrationTest, ReadsTheExampleFileAndConvertsToSi) {
  auto cal = LoadCalibrationFile(kCalPath);
  ASSERT_TRUE(cal.ok()) << cal.status().ToString();
  EXPECT_EQ(cal->serial, "FT99999");
  EXPECT_EQ(cal->body_style, "Nano25");
  EXPECT_EQ(cal->family, "DAQ");
  EXPECT_EQ(cal->part_number, "SI-125-3");
  EXPECT_EQ(cal->force_units, "lbf");
  EXPECT_EQ(cal->torque_units, "lbf-in");
  EXPECT_EQ(cal->dist_units, "in");
  EXPECT_DOUBLE_EQ(cal->output_range_V, 20.0);
  EXPECT_TRUE(cal->hw_temp_comp);
  EXPECT_TRUE(cal->output_bipolar);
  EXPECT_FALSE(cal->cable_loss_detection);
  // Row Fx column 3 is -6.41930 lbf/V; row Ty column 0 is 12.91442 lbf·in/V.
  EXPECT_DOUBLE_EQ(cal->matrix_file_units(0, 3), -6.41930);
  EXPECT_DOUBLE_EQ(cal->matrix(0, 3), -6.41930 * 4.44822);
  EXPECT_DOUBLE_EQ(cal->matrix(4, 0), 12.91442 * 0.112985);
  EXPECT_DOUBLE_EQ(cal->max_si[2], 56 * 4.44822);
  EXPECT_DOUBLE_EQ(cal->max_si[5], 30 * 0.112985);
  EXPECT_DOUBLE_EQ(cal->basic_transform.displacement_m[2], 0.3825 * 0.0254);
  ASSERT_TRUE(cal->thermistor);
  EXPECT_DOUBLE_EQ(*cal->thermistor, 1.2034);
  ASSERT_TRUE(cal->bias_slope);
  EXPECT_DOUBLE_EQ((*cal->bias_slope)[0], -0.00521);
  EXPECT_EQ(cal->channel_count(), 7);
  // A unit voltage on gauge 0 gives the first column.
  Vector6d v = Vector6d::Zero();
  v[0] = 1.0;
  const Vector6d w = cal->Apply(v);
  EXPECT_DOUBLE_EQ(w[2], 3.41107 * 4.44822);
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
  std::string swapped = Variant("Name=\"Fx\" values=\"1 0 0 0 0 0\"", "Name=\"Fy\" values=\"1 0 0 0 0 0\"");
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
      {"</Calibration>", "</Calibratio>", "bad.cal:10:3", "closes <Calibration>"},
      {"values=\"1 0 0 0 0 0\"", "values=\"nan 0 0 0 0 0\"", "bad.cal:4:5", "finite"},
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

TEST(UnitsTest, FactorsFromDevicesMd) {
  EXPECT_DOUBLE_EQ(*ForceUnitToNewtons("lbf"), 4.44822);
  EXPECT_DOUBLE_EQ(*ForceUnitToNewtons("N"), 1.0);
  EXPECT_DOUBLE_EQ(*ForceUnitToNewtons("kN"), 1000.0);
  EXPECT_DOUBLE_EQ(*TorqueUnitToNewtonMetres("lbf-in"), 0.112985);
  EXPECT_DOUBLE_EQ(*TorqueUnitToNewtonMetres("N-m"), 1.0);
  EXPECT_DOUBLE_EQ(*TorqueUnitToNewtonMetres("Nm"), 1.0);
  EXPECT_DOUBLE_EQ(*TorqueUnitToNewtonMetres("N\xC2\xB7mm"), 0.001);
  EXPECT_DOUBLE_EQ(*TorqueUnitToNewtonMetres("lbf-ft"), 0.112985 * 12);
  EXPECT_DOUBLE_EQ(*DistanceUnitToMetres("in"), 0.0254);
  EXPECT_DOUBLE_EQ(*DistanceUnitToMetres("mm"), 0.001);
  EXPECT_FALSE(ForceUnitToNewtons("Nm").ok());
  EXPECT_FALSE(TorqueUnitToNewtonMetres("N").ok());
  for (int code = 1; code <= 6; ++code) {
    EXPECT_TRUE(NetFtForceCodeToNewtons(code).ok());
    EXPECT_TRUE(NetFtTorqueCodeToNewtonMetres(code).ok());
    // Every code's name parses back to the same factor.
    EXPECT_DOUBLE_EQ(*ForceUnitToNewtons(NetFtForceCodeName(code)), *NetFtForceCodeToNewtons(code));
    EXPECT_DOUBLE_EQ(*TorqueUnitToNewtonMetres(NetFtTorqueCodeName(code)),
                     *NetFtTorqueCodeToNewtonMetres(code));
  }
  EXPECT_FALSE(NetFtForceCodeToNewtons(0).ok());
  EXPECT_FALSE(NetFtTorqueCodeToNewtonMetres(7).ok());
}

}  // namespace
}  // namespace samara::drivers::ati
