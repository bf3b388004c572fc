// The bench CSV loaders: what a good file gives (values in SI, the CSV line
// of every point, surviving comment and blank lines), and every refusal
// with its exact message naming file:line and the column.
#include "lib/inputs/bench_points.h"

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "lib/inputs/wing_geometry.h"
#include "test/lib/inputs/test_files.h"

namespace samara::inputs {
namespace {

using testing::Refusal;
using testing::Table;
using testing::TempDir;

// ---------------------------------------------------------------- motor

TEST(LoadMotorPointsTest, GivesEveryRowWithItsLine) {
  const auto data = LoadMotorPoints(Table(
      "u_m,current,omega\n# bench 2026-12-18\n1,0.5,1000\n\n2,0.9,2100\n3,1.4,3100\n", "M.csv"));
  ASSERT_TRUE(data.ok()) << data.status().message();
  EXPECT_EQ(data->source, "M.csv");
  ASSERT_EQ(data->points.size(), 3u);
  EXPECT_EQ(data->lines, (std::vector<int>{3, 5, 6}));
  EXPECT_DOUBLE_EQ(data->points[1].u_m_V, 2.0);
  EXPECT_DOUBLE_EQ(data->points[1].current_A, 0.9);
  EXPECT_DOUBLE_EQ(data->points[1].omega_rad_per_s, 2100.0);
}

TEST(LoadMotorPointsTest, ColumnsAreFoundByName) {
  const auto data = LoadMotorPoints(
      Table("omega,note,current,u_m\n1000,a,0.5,1\n2100,b,0.9,2\n3100,c,1.4,3\n", "M.csv"));
  ASSERT_TRUE(data.ok()) << data.status().message();
  EXPECT_DOUBLE_EQ(data->points[2].u_m_V, 3.0);
  EXPECT_DOUBLE_EQ(data->points[2].omega_rad_per_s, 3100.0);
}

TEST(LoadMotorPointsTest, RefusesEachBadCellNamingLineAndColumn) {
  const std::string head = "u_m,current,omega\n1,0.5,1000\n# c\n";  // data on lines 2, 4, ...
  struct Case {
    std::string rows;
    std::string message;
  };
  const Case cases[] = {
      {"2,0.9,abc\n3,1,3000\n", "M.csv:4: column 'omega': 'abc' is not a number"},
      {"2,nan,2000\n3,1,3000\n", "M.csv:4: column 'current': 'nan' is not a finite number"},
      {"-inf,0.9,2000\n3,1,3000\n", "M.csv:4: column 'u_m': '-inf' is not a finite number"},
      {"2,0.9,-5\n3,1,3000\n", "M.csv:4: column 'omega': '-5' must not be negative"},
      {"2,,2000\n3,1,3000\n", "M.csv:4: column 'current': empty value"},
      {"2,0.9,1e308\n3,1,3000\n",
       "M.csv:4: column 'omega': 1e+308 rad/s is outside the plausible range 0 to 20000 rad/s"},
      {"2,1e200,2000\n3,1,3000\n",
       "M.csv:4: column 'current': 1e+200 A is outside the plausible range -100 to 100 A"},
      {"1e5,0.9,2000\n3,1,3000\n",
       "M.csv:4: column 'u_m': 100000 V is outside the plausible range -100 to 100 V"},
  };
  for (const Case& c : cases) {
    EXPECT_EQ(Refusal(LoadMotorPoints(Table(head + c.rows, "M.csv"))), c.message) << c.rows;
  }
}

TEST(LoadMotorPointsTest, RefusesAMissingColumnListingTheOthers) {
  EXPECT_EQ(Refusal(LoadMotorPoints(Table("u_m,omega\n1,2\n", "M.csv"))),
            "M.csv: missing column 'current' (found: u_m, omega)");
}

TEST(LoadMotorPointsTest, RefusesTooFewRowsForTheFit) {
  const auto data = LoadMotorPoints(Table("u_m,current,omega\n1,0.5,1000\n2,0.9,2000\n", "M.csv"));
  EXPECT_EQ(Refusal(data), "M.csv: 2 data rows; the motor fit (2 parameters) needs at least 3");
  EXPECT_EQ(data.status().code(), StatusCode::kInvalidArgument);
}

TEST(LoadMotorPointsTest, FromAFileRefusesMissingEmptyAndHeaderOnlyFiles) {
  TempDir dir;
  EXPECT_EQ(Refusal(LoadMotorPoints(dir.File("none.csv"))),
            dir.File("none.csv") + ": no such file");
  EXPECT_EQ(Refusal(LoadMotorPoints(dir.Write("empty.csv", ""))),
            dir.File("empty.csv") + ": empty file (no header row)");
  EXPECT_EQ(Refusal(LoadMotorPoints(dir.Write("comments.csv", "# nothing\n\n"))),
            dir.File("comments.csv") + ": empty file (no header row)");
  EXPECT_EQ(Refusal(LoadMotorPoints(dir.Write("header.csv", "u_m,current,omega\n"))),
            dir.File("header.csv") + ": no data rows after the header (line 1)");
  const auto good = LoadMotorPoints(dir.Write("M.csv",
                                              "u_m,current,omega\n1,0.5,1000\n"
                                              "2,0.9,2100\n3,1.4,3100\n"));
  ASSERT_TRUE(good.ok()) << good.status().message();
  EXPECT_EQ(good->source, dir.File("M.csv"));
  EXPECT_EQ(good->lines, (std::vector<int>{2, 3, 4}));
}

// ---------------------------------------------------------------- tare

TEST(LoadTarePointsTest, GivesEveryRowWithItsLine) {
  const auto data = LoadTarePoints(Table("omega,torque\n\n2,-1e-4\n# x\n4,-4e-4\n", "T.csv"));
  ASSERT_TRUE(data.ok()) << data.status().message();
  EXPECT_EQ(data->lines, (std::vector<int>{3, 5}));
  EXPECT_DOUBLE_EQ(data->points[1].omega_rad_per_s, 4.0);
  EXPECT_DOUBLE_EQ(data->points[1].torque_N_m, -4e-4);
}

TEST(LoadTarePointsTest, RefusesBadCellsAndTooFewRows) {
  EXPECT_EQ(Refusal(LoadTarePoints(Table("omega,torque\n2,-1e-4\n4,x\n", "T.csv"))),
            "T.csv:3: column 'torque': 'x' is not a number");
  EXPECT_EQ(Refusal(LoadTarePoints(Table("omega,torque\n2,-1e-4\n4,1e308\n", "T.csv"))),
            "T.csv:3: column 'torque': 1e+308 N·m is outside the plausible range -100 to 100 N·m");
  EXPECT_EQ(
      Refusal(LoadTarePoints(Table("omega,torque\n2,-1e-4\n1e308,-2e-4\n", "T.csv"))),
      "T.csv:3: column 'omega': 1e+308 rad/s is outside the plausible range 0 to 20000 rad/s");
  EXPECT_EQ(Refusal(LoadTarePoints(Table("omega,torque\n2,-1e-4\n", "T.csv"))),
            "T.csv: 1 data row; the platform-drag fit (1 parameter) needs at least 2");
  EXPECT_EQ(Refusal(LoadTarePoints(Table("omega\n2\n3\n", "T.csv"))),
            "T.csv: missing column 'torque' (found: omega)");
}

// ---------------------------------------------------------------- ctcq

constexpr char kCtcqHead[] = "config,wing,beta_deg,omega,thrust,torque\n";

TEST(LoadCtcqPointsTest, GroupsRowsByConfigInOrderOfFirstAppearance) {
  const auto data = LoadCtcqPoints(Table(std::string(kCtcqHead) + "B,w2,30,10,0.05,0.003\n"
                                                                  "A,w1,20,10,0.03,0.002\n"
                                                                  "# second speed\n"
                                                                  "B,w2,30,20,0.2,0.012\n"
                                                                  "\n"
                                                                  "A,w1,20,20,0.12,0.008\n"));
  ASSERT_TRUE(data.ok()) << data.status().message();
  EXPECT_EQ(data->num_rows, 4u);
  ASSERT_EQ(data->configs.size(), 2u);
  const CtcqConfiguration& b = data->configs[0];
  EXPECT_EQ(b.config, "B");
  EXPECT_EQ(b.wing, "w2");
  EXPECT_DOUBLE_EQ(b.beta_deg, 30.0);
  EXPECT_EQ(b.lines, (std::vector<int>{2, 5}));
  ASSERT_EQ(b.points.size(), 2u);
  EXPECT_DOUBLE_EQ(b.points[1].omega_rad_per_s, 20.0);
  EXPECT_DOUBLE_EQ(b.points[1].thrust_N, 0.2);
  EXPECT_DOUBLE_EQ(b.points[1].torque_N_m, 0.012);
  EXPECT_EQ(data->configs[1].config, "A");
  EXPECT_EQ(data->configs[1].lines, (std::vector<int>{3, 7}));
  EXPECT_EQ(data->Speeds(), (std::vector<double>{10, 20, 10, 20}));
}

TEST(LoadCtcqPointsTest, RefusesEachBadInputWithItsMessage) {
  const std::string a = "A,w1,20,10,0.03,0.002\nA,w1,20,20,0.12,0.008\n";
  struct Case {
    std::string text;
    std::string message;
  };
  const Case cases[] = {
      {"config,wing,beta_deg,omega,thrust\nA,w,1,2,3\n",
       "P.csv: missing column 'torque' (found: config, wing, beta_deg, omega, thrust)"},
      {kCtcqHead + a + "A,w1,20,-10,0.1,0.01\n",
       "P.csv:4: column 'omega': '-10' must not be negative"},
      {kCtcqHead + a + "A,w1,20,NaN,0.1,0.01\n",
       "P.csv:4: column 'omega': 'NaN' is not a finite number"},
      {kCtcqHead + a + "A,w1,20,30,lots,0.01\n",
       "P.csv:4: column 'thrust': 'lots' is not a number"},
      {kCtcqHead + a + "A,w1,20,30,1e308,0.01\n",
       "P.csv:4: column 'thrust': 1e+308 N is outside the plausible range -1000 to 1000 N"},
      {kCtcqHead + a + "A,w1,20,30,0.1,-1e300\n",
       "P.csv:4: column 'torque': -1e+300 N·m is outside the plausible range -100 to 100 N·m"},
      {kCtcqHead + a + "A,w1,20,1e308,0.1,0.01\n",
       "P.csv:4: column 'omega': 1e+308 rad/s is outside the plausible range 0 to 20000 rad/s"},
      {kCtcqHead + std::string("A,w,95,10,0.1,0.01\nA,w,95,20,0.3,0.02\n"),
       "P.csv:2: column 'beta_deg': pitch 95 deg is outside (-90, 90) deg"},
      {kCtcqHead + a + "B,w1,30,10,0.05,0.003\n",
       "P.csv: config 'B' has 1 point (line 4); C_T and C_Q need at least 2 speeds"},
      {kCtcqHead + a + "# moved\nA,w2,20,40,0.5,0.03\n",
       "P.csv:5: column 'wing': config 'A' is wing 'w1' on line 2, not 'w2'"},
      {kCtcqHead + a + "A,w1,25,40,0.5,0.03\n",
       "P.csv:4: column 'beta_deg': config 'A' has pitch 20 deg on line 2, not 25"},
      {kCtcqHead + a + ",w1,20,40,0.5,0.03\n", "P.csv:4: column 'config': empty value"},
  };
  for (const Case& c : cases) {
    EXPECT_EQ(Refusal(LoadCtcqPoints(Table(c.text))), c.message) << c.text;
  }
}

TEST(LoadCtcqPointsTest, FromAFileRefusesHeaderOnly) {
  TempDir dir;
  EXPECT_EQ(Refusal(LoadCtcqPoints(dir.Write("P.csv", kCtcqHead))),
            dir.File("P.csv") + ": no data rows after the header (line 1)");
}

// ---------------------------------------------------------------- wing coefficients

constexpr char kCoeffs[] =
    "config,wing,beta_deg,C_T,C_Q\nA,w1,10,1e-4,1e-5\n# c\nB,w1,30,3e-4,4e-5\nC,w2,50,3e-4,8e-5\n";

TEST(LoadCoefficientsTest, GivesEveryConfigurationWithItsLine) {
  const auto data = LoadCoefficients(Table(kCoeffs, "C.csv"));
  ASSERT_TRUE(data.ok()) << data.status().message();
  ASSERT_EQ(data->rows.size(), 3u);
  EXPECT_EQ(data->Lines(), (std::vector<int>{2, 4, 5}));
  const CoefficientRow& c = data->rows[2];
  EXPECT_EQ(c.config, "C");
  EXPECT_EQ(c.wing, "w2");
  EXPECT_DOUBLE_EQ(c.beta_deg, 50.0);
  EXPECT_DOUBLE_EQ(c.C_T, 3e-4);
  EXPECT_DOUBLE_EQ(c.C_Q, 8e-5);
  EXPECT_FALSE(c.C_T_se.has_value());
  EXPECT_FALSE(c.C_Q_se.has_value());
}

TEST(LoadCoefficientsTest, ReadsTheStandardErrorsCtcqWrites) {
  const auto data = LoadCoefficients(
      Table("config,wing,beta_deg,C_T,C_T_se,C_Q,C_Q_se,n\nA,w1,10,1e-4,1e-7,1e-5,2e-8,4\n"
            "B,w1,30,3e-4,3e-7,4e-5,4e-8,4\nC,w1,50,3e-4,5e-7,8e-5,6e-8,4\n",
            "C.csv"));
  ASSERT_TRUE(data.ok()) << data.status().message();
  ASSERT_TRUE(data->rows[1].C_T_se && data->rows[1].C_Q_se);
  EXPECT_DOUBLE_EQ(*data->rows[1].C_T_se, 3e-7);
  EXPECT_DOUBLE_EQ(*data->rows[1].C_Q_se, 4e-8);
}

TEST(LoadCoefficientsTest, RefusesEachBadInputWithItsMessage) {
  const std::string se_head = "config,wing,beta_deg,C_T,C_T_se,C_Q,C_Q_se\n";
  const std::string se_rows = "B,w1,30,3e-4,1e-7,4e-5,1e-8\nC,w1,50,3e-4,1e-7,8e-5,1e-8\n";
  struct Case {
    std::string text;
    std::string message;
  };
  const Case cases[] = {
      {"config,wing,beta_deg,C_T,C_Q\nA,w1,10,NaN,1e-5\n",
       "C.csv:2: column 'C_T': 'NaN' is not a finite number"},
      {"config,wing,beta_deg,C_T,C_Q\nA,w1,10,1e-4,1e-5\nB,w1,30,1e308,4e-5\nC,w1,50,3e-4,8e-5\n",
       "C.csv:3: column 'C_T': 1e+308 N·s² is outside the plausible range -10 to 10 N·s²"},
      {"config,wing,beta_deg,C_T\nA,w1,10,1e-4\n",
       "C.csv: missing column 'C_Q' (found: config, wing, beta_deg, C_T)"},
      {"config,wing,beta_deg,C_T,C_Q\nA,w1,10,1e-4,1e-5\nB,w1,30,3e-4,4e-5\n",
       "C.csv: 2 data rows; the lift/drag fit (4 parameters, 2 residuals per configuration) needs "
       "at least 3"},
      {std::string(kCoeffs) + "A,w1,20,2e-4,2e-5\n",
       "C.csv:6: column 'config': config 'A' appears twice (first on line 2)"},
      {"config,wing,beta_deg,C_T,C_Q\nA,w1,90,1e-4,1e-5\nB,w1,30,3e-4,4e-5\nC,w1,50,3e-4,8e-5\n",
       "C.csv:2: column 'beta_deg': pitch 90 deg is outside (-90, 90) deg"},
      {se_head + "A,w1,10,1e-4,1e-7,1e-5,-1e-8\n" + se_rows,
       "C.csv:2: column 'C_Q_se': '-1e-8' must not be negative"},
      {se_head + "A,w1,10,1e-4,1e300,1e-5,1e-8\n" + se_rows,
       "C.csv:2: column 'C_T_se': 1e+300 N·s² is outside the plausible range 0 to 10 N·s²"},
      {"config,wing,beta_deg,C_T,C_T_se,C_Q\nA,w1,10,1e-4,1e-7,1e-5\n",
       "C.csv: missing column 'C_Q_se' (found: config, wing, beta_deg, C_T, C_T_se, C_Q)"},
  };
  for (const Case& c : cases) {
    EXPECT_EQ(Refusal(LoadCoefficients(Table(c.text, "C.csv"))), c.message) << c.text;
  }
}

TEST(WingConfigurationsTest, PairsEachConfigurationWithItsWing) {
  const auto coefficients = LoadCoefficients(Table(kCoeffs, "C.csv"));
  const auto wings = LoadWingGeometry(
      Table("wing,r,chord\nw1,0.03,0.04\nw1,0.18,0.09\nw2,0.03,0.05\nw2,0.2,0.08\n", "W.csv"));
  ASSERT_TRUE(coefficients.ok() && wings.ok());
  const auto configs = WingConfigurations(*coefficients, *wings);
  ASSERT_TRUE(configs.ok()) << configs.status().message();
  ASSERT_EQ(configs->size(), 3u);
  EXPECT_EQ((*configs)[2].config, "C");
  EXPECT_EQ((*configs)[2].wing, "w2");
  EXPECT_DOUBLE_EQ((*configs)[2].pitch_rad, 50.0 * std::numbers::pi / 180.0);
  EXPECT_DOUBLE_EQ((*configs)[2].C_Q, 8e-5);
}

TEST(WingConfigurationsTest, RefusesAWingTheGeometryLacksNamingTheLine) {
  const auto coefficients = LoadCoefficients(Table(kCoeffs, "C.csv"));
  const auto wings = LoadWingGeometry(Table("wing,r,chord\nw1,0.03,0.04\nw1,0.18,0.09\n", "W.csv"));
  ASSERT_TRUE(coefficients.ok() && wings.ok());
  const auto configs = WingConfigurations(*coefficients, *wings);
  EXPECT_EQ(Refusal(configs), "C.csv:5: column 'wing': no wing 'w2' in W.csv (found: w1)");
  EXPECT_EQ(configs.status().code(), StatusCode::kNotFound);
}

// ---------------------------------------------------------------- prop

TEST(LoadPropellerPointsTest, GivesMeasuredSpeedPointsWithOrWithoutTorque) {
  const auto thrust_only = LoadPropellerPoints(
      Table("omega,v_s,thrust\n1000,0,0.02\n# gust\n1500,2,0.05\n2000,4,0.08\n"));
  ASSERT_TRUE(thrust_only.ok()) << thrust_only.status().message();
  EXPECT_EQ(thrust_only->lines, (std::vector<int>{2, 4, 5}));
  EXPECT_DOUBLE_EQ(thrust_only->points[1].v_s_m_per_s, 2.0);
  EXPECT_FALSE(thrust_only->points[1].torque_N_m.has_value());

  const auto with_torque = LoadPropellerPoints(
      Table("omega,v_s,thrust,torque\n1000,0,0.02,1e-4\n1500,0,0.05,2e-4\n2000,0,0.08,4e-4\n"));
  ASSERT_TRUE(with_torque.ok()) << with_torque.status().message();
  ASSERT_TRUE(with_torque->points[2].torque_N_m.has_value());
  EXPECT_DOUBLE_EQ(*with_torque->points[2].torque_N_m, 4e-4);
}

TEST(LoadPropellerPointsTest, RefusesEachBadInputWithItsMessage) {
  const auto missing = LoadPropellerPoints(Table("u_m,v_s,thrust\n1,0,0.02\n"));
  EXPECT_EQ(Refusal(missing), "P.csv: missing column 'omega' (found: u_m, v_s, thrust)");
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);  // the CLI adds its hint
  EXPECT_EQ(Refusal(LoadPropellerPoints(Table("omega,v_s,thrust\n1000,0,0.02\n0,0,0\n"))),
            "P.csv:3: column 'omega': '0' must be positive");
  EXPECT_EQ(
      Refusal(LoadPropellerPoints(Table("omega,v_s,thrust\n1000,0,0.02\n1e308,0,0.05\n"))),
      "P.csv:3: column 'omega': 1e+308 rad/s is outside the plausible range 0 to 20000 rad/s");
  EXPECT_EQ(Refusal(LoadPropellerPoints(
                Table("omega,v_s,thrust,torque\n1000,0,0.02,1e-4\n1500,0,0.05,1e308\n"))),
            "P.csv:3: column 'torque': 1e+308 N·m is outside the plausible range -100 to 100 N·m");
  EXPECT_EQ(Refusal(LoadPropellerPoints(Table("omega,v_s,thrust\n1000,0,0.02\n1500,0,0.05\n"))),
            "P.csv: 2 data rows; the propeller fit (2 parameters) needs at least 3");
  EXPECT_EQ(Refusal(LoadPropellerPoints(
                Table("omega,v_s,thrust,torque\n1000,0,0.02,1e-4\n1500,0,0.05,2e-4\n"))),
            "P.csv: 2 data rows; the propeller fit (4 parameters, thrust and torque) needs at "
            "least 3");
}

TEST(LoadMotorPropellerPointsTest, GivesMotorDrivenPointsWithOptionalSpeed) {
  const auto data = LoadMotorPropellerPoints(
      Table("u_m,v_s,thrust,omega\n1,0,0.02,500\n2,0,0.06,1000\n\n3,0,0.11,1500\n2,5,0.04,900\n"
            "2,10,0.01,950\n"));
  ASSERT_TRUE(data.ok()) << data.status().message();
  EXPECT_EQ(data->lines, (std::vector<int>{2, 3, 5, 6, 7}));
  ASSERT_TRUE(data->points[3].omega_rad_per_s.has_value());
  EXPECT_DOUBLE_EQ(*data->points[3].omega_rad_per_s, 900.0);
  EXPECT_DOUBLE_EQ(data->points[3].v_s_m_per_s, 5.0);

  const auto no_speed = LoadMotorPropellerPoints(
      Table("u_m,v_s,thrust\n1,0,0.02\n2,0,0.06\n3,0,0.11\n2,5,0.04\n2,10,0.01\n"));
  ASSERT_TRUE(no_speed.ok()) << no_speed.status().message();
  EXPECT_FALSE(no_speed->points[0].omega_rad_per_s.has_value());
}

TEST(LoadMotorPropellerPointsTest, RefusesEachBadInputWithItsMessage) {
  const std::string rest = "3,0,0.11\n2,5,0.04\n2,10,0.01\n";
  const auto missing = LoadMotorPropellerPoints(Table("omega,v_s,thrust\n1000,0,0.02\n"));
  EXPECT_EQ(Refusal(missing), "P.csv: missing column 'u_m' (found: omega, v_s, thrust)");
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
  EXPECT_EQ(Refusal(LoadMotorPropellerPoints(Table("u_m,v_s,thrust\n1,0,0.02\n0,0,0\n" + rest))),
            "P.csv:3: column 'u_m': '0' must be positive");
  EXPECT_EQ(Refusal(LoadMotorPropellerPoints(Table("u_m,v_s,thrust\n1,-2,0.02\n" + rest))),
            "P.csv:2: column 'v_s': '-2' must not be negative");
  EXPECT_EQ(
      Refusal(LoadMotorPropellerPoints(Table("u_m,v_s,thrust\n1,0,0.02\n2,1e308,0.06\n" + rest))),
      "P.csv:3: column 'v_s': 1e+308 m/s is outside the plausible range 0 to 100 m/s");
  EXPECT_EQ(
      Refusal(LoadMotorPropellerPoints(Table("u_m,v_s,thrust\n1,0,0.02\n2,0,1e308\n" + rest))),
      "P.csv:3: column 'thrust': 1e+308 N is outside the plausible range -1000 to 1000 N");
  EXPECT_EQ(
      Refusal(
          LoadMotorPropellerPoints(Table("u_m,v_s,thrust,omega\n1,0,0.02,500\n2,0,0.06,1e308\n"))),
      "P.csv:3: column 'omega': 1e+308 rad/s is outside the plausible range 0 to 20000 rad/s");
  EXPECT_EQ(Refusal(LoadMotorPropellerPoints(
                Table("u_m,v_s,thrust\n1,0,0.02\n2,0,0.06\n3,0,0.11\n2,5,0.04\n"))),
            "P.csv: 4 data rows; the motor-driven propeller fit (4 parameters) needs at least 5");
}

}  // namespace
}  // namespace samara::inputs
