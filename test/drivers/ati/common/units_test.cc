#include "drivers/ati/common/units.h"

#include <gtest/gtest.h>

namespace samara::drivers::ati {
namespace {

// ATIDAQ's ftconfig.c gives each unit per lbf, lbf-in or in; these are its
// printed figures turned into SI, so each spelling is checked against what
// ATIDAQ would make of it (to its ~11 printed digits).
constexpr double kAtidaqNewtonsPerLbf = 4.44822161526;
constexpr double kAtidaqNewtonMetresPerLbfIn = 0.112984829028;

TEST(UnitsTest, ExactFactorsAgreeWithAtidaqsPrintedOnes) {
  EXPECT_NEAR(kNewtonsPerLbf, kAtidaqNewtonsPerLbf, 1e-11);
  EXPECT_NEAR(kNewtonMetresPerLbfIn, kAtidaqNewtonMetresPerLbfIn, 1e-12);
  EXPECT_DOUBLE_EQ(*ForceUnitToNewtons("N"), 1.0);
  EXPECT_DOUBLE_EQ(*TorqueUnitToNewtonMetres("N-m"), 1.0);
}

TEST(UnitsTest, EverySpellingAtidaqAccepts) {
  struct Case {
    const char* name;
    double atidaq_per_reference;  // ForceConv / TorqueConv / DistConv of ftconfig.c
  };
  const Case forces[] = {{"lb", 1},          {"lbf", 1},           {"klb", 0.001},
                         {"klbf", 0.001},    {"N", 4.44822161526}, {"kN", 0.00444822161526},
                         {"kg", 0.45359237}, {"g", 453.59237}};
  for (const Case& c : forces) {
    auto f = ForceUnitToNewtons(c.name);
    ASSERT_TRUE(f.ok()) << c.name;
    EXPECT_NEAR(*f, kAtidaqNewtonsPerLbf / c.atidaq_per_reference, 1e-10 * *f) << c.name;
  }
  const Case torques[] = {{"in-lb", 1},
                          {"in-lbf", 1},
                          {"lb-in", 1},
                          {"lbf-in", 1},
                          {"ft-lb", 0.08333333333},
                          {"lb-ft", 0.08333333333},
                          {"ft-lbf", 0.08333333333},
                          {"lbf-ft", 0.08333333333},
                          {"N-m", 0.112984829028},
                          {"Nm", 0.112984829028},
                          {"N-mm", 112.984829028},
                          {"Nmm", 112.984829028},
                          {"kg-cm", 1.1521246198},
                          {"kgcm", 1.1521246198},
                          {"kN-m", 0.000112984829028},
                          {"kNm", 0.000112984829028}};
  for (const Case& c : torques) {
    auto t = TorqueUnitToNewtonMetres(c.name);
    ASSERT_TRUE(t.ok()) << c.name;
    EXPECT_NEAR(*t, kAtidaqNewtonMetresPerLbfIn / c.atidaq_per_reference, 1e-9 * *t) << c.name;
  }
  const Case distances[] = {
      {"in", 1}, {"m", 0.0254}, {"cm", 2.54}, {"mm", 25.4}, {"ft", 0.08333333333}};
  for (const Case& c : distances) {
    auto d = DistanceUnitToMetres(c.name);
    ASSERT_TRUE(d.ok()) << c.name;
    EXPECT_NEAR(*d, kMetresPerInch / c.atidaq_per_reference, 1e-9 * *d) << c.name;
  }
  for (const char* deg : {"deg", "degree", "degrees"})
    EXPECT_DOUBLE_EQ(*AngleUnitToDegrees(deg), 1.0);
  for (const char* rad : {"rad", "radian", "radians"}) {
    EXPECT_DOUBLE_EQ(*AngleUnitToDegrees(rad), 180.0 / 3.14159265358979323846);
  }
  // A few more than ATIDAQ: case and separators do not matter.
  EXPECT_DOUBLE_EQ(*TorqueUnitToNewtonMetres("N\xC2\xB7mm"), 0.001);
  EXPECT_DOUBLE_EQ(*TorqueUnitToNewtonMetres("lbf ft"), 12 * kNewtonMetresPerLbfIn);
}

TEST(UnitsTest, WrongKindsAndUnknownNamesAreRefused) {
  EXPECT_FALSE(ForceUnitToNewtons("Nm").ok());
  EXPECT_FALSE(ForceUnitToNewtons("stone").ok());
  EXPECT_FALSE(TorqueUnitToNewtonMetres("N").ok());
  EXPECT_FALSE(DistanceUnitToMetres("yd").ok());
  EXPECT_FALSE(AngleUnitToDegrees("grad").ok());
  EXPECT_NE(ForceUnitToNewtons("stone").status().message().find("unknown force unit 'stone'"),
            std::string::npos);
}

TEST(UnitsTest, NetFtCodesMatchTheirNames) {
  for (int code = 1; code <= 6; ++code) {
    EXPECT_TRUE(NetFtForceCodeToNewtons(code).ok());
    EXPECT_TRUE(NetFtTorqueCodeToNewtonMetres(code).ok());
    // Every code's name parses back to the same factor.
    EXPECT_DOUBLE_EQ(*ForceUnitToNewtons(NetFtForceCodeName(code)), *NetFtForceCodeToNewtons(code));
    EXPECT_DOUBLE_EQ(*TorqueUnitToNewtonMetres(NetFtTorqueCodeName(code)),
                     *NetFtTorqueCodeToNewtonMetres(code));
  }
  EXPECT_DOUBLE_EQ(*NetFtForceCodeToNewtons(1), kNewtonsPerLbf);
  EXPECT_FALSE(NetFtForceCodeToNewtons(0).ok());
  EXPECT_FALSE(NetFtTorqueCodeToNewtonMetres(7).ok());
}

}  // namespace
}  // namespace samara::drivers::ati
