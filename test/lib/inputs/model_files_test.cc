// The model-file loaders (motor.json, prop.json, wing.json) and the JSON
// reading under them: values, data_range, `converged: false`, and each
// refusal naming the file and the key.
#include "lib/inputs/model_files.h"

#include <string>

#include <gtest/gtest.h>

#include "lib/inputs/json_file.h"
#include "lib/inputs/ranges.h"
#include "test/lib/inputs/test_files.h"

namespace samara::inputs {
namespace {

using nlohmann::json;
using testing::Refusal;
using testing::TempDir;

constexpr char kHint[] = "(expected the JSON that `samara sysid motor --json` writes)";

TEST(MotorFromJsonTest, ReadsTheConstants) {
  const auto motor =
      MotorFromJson(json::parse(R"({"k_m": 6.58e-4, "R_m": 0.87, "n": 15})"), "m.json");
  ASSERT_TRUE(motor.ok()) << motor.status().message();
  EXPECT_DOUBLE_EQ(motor->k_m_V_s_per_rad, 6.58e-4);
  EXPECT_DOUBLE_EQ(motor->R_m_ohm, 0.87);
}

TEST(MotorFromJsonTest, RefusesEachBadKeyNamingIt) {
  struct Case {
    const char* text;
    std::string message;
  };
  const Case cases[] = {
      {R"({"k_m": 6.58e-4})", std::string("m.json: missing key 'R_m' ") + kHint},
      {R"({"k_m": 6.58e-4, "R_m": -1})", "m.json: key 'R_m' must be positive, found -1"},
      {R"({"k_m": "x", "R_m": 1})", "m.json: key 'k_m' must be a number, found string"},
      {R"({"k_m": 1e308, "R_m": 0.87})",
       "m.json: key 'k_m': 1e+308 V·s/rad is outside the plausible range 0 to 10 V·s/rad"},
      {R"({"k_m": 6.58e-4, "R_m": 1e5})",
       "m.json: key 'R_m': 100000 Ω is outside the plausible range 0 to 10000 Ω"},
  };
  for (const Case& c : cases) {
    EXPECT_EQ(Refusal(MotorFromJson(json::parse(c.text), "m.json")), c.message) << c.text;
  }
}

TEST(LoadMotorModelTest, RefusesMissingInvalidAndNonObjectFiles) {
  TempDir dir;
  EXPECT_EQ(Refusal(LoadMotorModel(dir.File("m.json"))), dir.File("m.json") + ": no such file");
  const std::string invalid =
      Refusal(LoadMotorModel(dir.Write("bad.json", "{\"k_m\": 6.58e-4,\n")));
  EXPECT_EQ(invalid.rfind(dir.File("bad.json") + ": not valid JSON: parse error at line 2", 0), 0u)
      << invalid;
  EXPECT_EQ(Refusal(LoadMotorModel(dir.Write("array.json", "[1, 2]"))),
            dir.File("array.json") + ": expected a JSON object {...}, found array");
  const std::string huge = Refusal(LoadMotorModel(dir.Write("huge.json", R"({"k_m": 1e999})")));
  EXPECT_EQ(huge.rfind(dir.File("huge.json") + ": not valid JSON", 0), 0u) << huge;
  const auto motor = LoadMotorModel(dir.Write("m.json", R"({"k_m": 6.58e-4, "R_m": 0.87})"));
  ASSERT_TRUE(motor.ok()) << motor.status().message();
  EXPECT_DOUBLE_EQ(motor->R_m_ohm, 0.87);
}

constexpr char kPropJson[] =
    R"({"c1": 6.23e-8, "c2": 0.535, "c3": 2.32e-10, "kappa_p": 1.2, "radius": 0.02,
        "rho": 1.204, "k_m": 6.58e-4, "R_m": 0.87,
        "data_range": {"u_m": {"min": 1, "max": 3, "unit": "V"},
                       "v_s": {"min": 0, "max": 10},
                       "bad": {"min": 5, "max": 1, "unit": "x"},
                       "text": "not a range"}})";

TEST(PropellerModelFromJsonTest, ReadsCoefficientsSpecMotorAndDataRange) {
  const auto file = PropellerModelFromJson(json::parse(kPropJson), "prop.json");
  ASSERT_TRUE(file.ok()) << file.status().message();
  EXPECT_DOUBLE_EQ(file->coefficients.c1, 6.23e-8);
  EXPECT_DOUBLE_EQ(file->coefficients.kappa_p, 1.2);
  EXPECT_DOUBLE_EQ(file->spec.radius_m, 0.02);
  EXPECT_DOUBLE_EQ(file->spec.rho_kg_per_m3, 1.204);
  ASSERT_TRUE(file->motor.has_value());
  EXPECT_DOUBLE_EQ(file->motor->k_m_V_s_per_rad, 6.58e-4);
  EXPECT_TRUE(file->identified);
  // Entries that are not finite numbers with min ≤ max are skipped.
  ASSERT_EQ(file->data_range.size(), 2u);
  EXPECT_EQ(file->data_range[0].quantity, "u_m");
  EXPECT_EQ(file->data_range[0].unit, "V");
  EXPECT_DOUBLE_EQ(file->data_range[0].max, 3.0);
  EXPECT_EQ(file->data_range[1].quantity, "v_s");
  EXPECT_EQ(file->data_range[1].unit, "");
}

TEST(PropellerModelFromJsonTest, AFitWithoutMotorOrThatFailedSaysSo) {
  json object = json::parse(kPropJson);
  object.erase("k_m");
  object.erase("R_m");
  object["converged"] = false;
  const auto file = PropellerModelFromJson(object, "prop.json");
  ASSERT_TRUE(file.ok()) << file.status().message();
  EXPECT_FALSE(file->motor.has_value());
  EXPECT_FALSE(file->identified);
}

TEST(PropellerModelFromJsonTest, RefusesEachBadKeyNamingIt) {
  EXPECT_EQ(Refusal(PropellerModelFromJson(
                json::parse(R"({"c1": 6.23e-8, "c2": 0.535, "radius": 0.02})"), "prop.json")),
            "prop.json: missing key 'c3' (the propeller was fitted to thrust only; fit it with "
            "--motor, or give a `torque` column, to get the torque coefficients)");
  EXPECT_EQ(Refusal(PropellerModelFromJson(
                json::parse(R"({"c1": 6.23e-8, "c2": 0.535, "c3": 2e-10, "kappa_p": 1.2})"),
                "prop.json")),
            "prop.json: missing key 'radius' (expected the JSON that `samara sysid prop --json` "
            "writes)");
  json huge = json::parse(kPropJson);
  huge["c1"] = 1e308;
  EXPECT_EQ(Refusal(PropellerModelFromJson(huge, "prop.json")),
            "prop.json: key 'c1': 1e+308 N·s² is outside the plausible range 0 to 1000 N·s²");
  json negative = json::parse(kPropJson);
  negative["kappa_p"] = -0.5;
  EXPECT_EQ(Refusal(PropellerModelFromJson(negative, "prop.json")),
            "prop.json: key 'kappa_p' must not be negative, found -0.5");
  json bad_motor = json::parse(kPropJson);
  bad_motor.erase("R_m");
  EXPECT_EQ(Refusal(PropellerModelFromJson(bad_motor, "prop.json")),
            "prop.json: missing key 'R_m' (expected the JSON that `samara sysid motor --json` "
            "writes)");
}

TEST(LoadPropellerModelTest, ReadsTheFile) {
  TempDir dir;
  const auto file = LoadPropellerModel(dir.Write("prop.json", kPropJson));
  ASSERT_TRUE(file.ok()) << file.status().message();
  EXPECT_DOUBLE_EQ(file->coefficients.c3, 2.32e-10);
  EXPECT_EQ(
      Refusal(LoadPropellerModel(dir.Write("empty.json", "")))
          .rfind(dir.File("empty.json") + ": not valid JSON: parse error at line 1, column 1", 0),
      0u);
}

TEST(LiftDragModelFromJsonTest, ReadsCoefficientsAndRefusesAbsurdOnes) {
  const auto file = LiftDragModelFromJson(
      json::parse(R"({"C_L0": 0.1, "C_L1": 1.7, "C_D0": 0.04, "C_D1": 1.1, "rho": 1.2,
                      "converged": true, "data_range": {"beta_deg": {"min": 10, "max": 50}}})"),
      "w.json");
  ASSERT_TRUE(file.ok()) << file.status().message();
  EXPECT_DOUBLE_EQ(file->coefficients.C_L1, 1.7);
  EXPECT_DOUBLE_EQ(file->rho, 1.2);
  EXPECT_TRUE(file->identified);
  ASSERT_EQ(file->data_range.size(), 1u);
  EXPECT_DOUBLE_EQ(file->data_range[0].min, 10.0);

  EXPECT_EQ(
      Refusal(LiftDragModelFromJson(
          json::parse(R"({"C_L0": 0.1, "C_L1": 1e308, "C_D0": 0.04, "C_D1": 1.1, "rho": 1.2})"),
          "w.json")),
      "w.json: key 'C_L1': 1e+308 - is outside the plausible range -10 to 10 -");
  EXPECT_EQ(
      Refusal(LiftDragModelFromJson(json::parse(R"({"C_L0": 0.1})"), "w.json")),
      "w.json: missing key 'C_L1' (expected the JSON that `samara sysid wing --json` writes)");
  TempDir dir;
  EXPECT_EQ(Refusal(LoadLiftDragModel(dir.File("w.json"))), dir.File("w.json") + ": no such file");
}

TEST(RequirePlausibleNumberTest, ChecksFinitenessSignAndRange) {
  const json object = json::parse(R"({"a": 5, "b": -1, "c": null})");
  const PlausibleRange range{0.0, 4.0, "m"};
  EXPECT_EQ(Refusal(RequirePlausibleNumber(object, "a", "f.json", NumberCheck::kFinite, range)),
            "f.json: key 'a': 5 m is outside the plausible range 0 to 4 m");
  EXPECT_EQ(
      Refusal(RequirePlausibleNumber(object, "b", "f.json", NumberCheck::kNonNegative, range)),
      "f.json: key 'b' must not be negative, found -1");
  EXPECT_EQ(Refusal(RequireNumber(object, "c", "f.json", NumberCheck::kFinite)),
            "f.json: key 'c' must be a number, found null");
  EXPECT_EQ(OutsideRangeText(1e308, ranges::kOmega),
            "1e+308 rad/s is outside the plausible range 0 to 20000 rad/s");
}

}  // namespace
}  // namespace samara::inputs
