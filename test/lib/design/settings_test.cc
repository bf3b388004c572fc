#include "lib/design/settings.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "lib/design/chord_polynomial.h"
#include "test/apps/sysid/cli_runner.h"
#include "test/lib/design/design_fixtures.h"

namespace samara::design {
namespace {

using samara::testing::TempDir;

TEST(SettingsTest, PaperSettingsLoad) {
  const DesignSettings s = testing::PaperSettings();
  EXPECT_DOUBLE_EQ(s.identified.models.lift_drag.C_L1, 1.70);
  EXPECT_DOUBLE_EQ(s.identified.models.motor.R_m_ohm, 0.87);
  EXPECT_NEAR(s.identified.se(4), 0.07e-4, 1e-18);
  EXPECT_DOUBLE_EQ(s.identified.models.propeller_radius_m, 0.02);
  EXPECT_DOUBLE_EQ(s.mass.motor_kg, 3.72e-3);
  EXPECT_DOUBLE_EQ(s.mass.film_thickness_m, 75e-6);
  EXPECT_DOUBLE_EQ(s.limits.r_max_m, 0.30);
  EXPECT_NEAR(s.limits.beta_max_rad, 50 * M_PI / 180, 1e-15);
  EXPECT_EQ(s.solver.starts, 12);
  ASSERT_TRUE(s.paper.power_W.has_value());
  EXPECT_DOUBLE_EQ(*s.paper.power_W, 3.48);
  EXPECT_EQ(s.parameter_sources.size(), 3u);
}

const char* kMinimal = R"([identified.wing]
C_L0 = 0.1
C_L1 = 1.7
C_D0 = 0.0437
C_D1 = 1.106
[identified.motor]
k_m = 6.58e-4
R_m = 0.87
[identified.prop]
radius_m = 0.02
c1 = 6.23e-8
c2 = 0.535
c3 = 2.32e-10
kappa_p = 1.2
)";

Result<DesignSettings> Parse(const std::string& text, const std::string& dir = "") {
  return ParseDesignSettings(text, "s.toml", dir);
}

TEST(SettingsTest, ErrorsNameTheFileLineColumnAndKey) {
  EXPECT_TRUE(Parse(kMinimal).ok());
  Result<DesignSettings> r = Parse(std::string(kMinimal) + "[vehicle]\nbatery_g = 8\n");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("s.toml:16:12: vehicle.batery_g: unknown key"),
            std::string::npos)
      << r.status().message();
  r = Parse(std::string(kMinimal) + "[vehicle]\nbattery_g = -8\n");
  EXPECT_NE(r.status().message().find("s.toml:16:13: vehicle.battery_g: must be >= 0"),
            std::string::npos)
      << r.status().message();
  r = Parse(std::string(kMinimal) + "[solver]\nstarts = \"many\"\n");
  EXPECT_NE(r.status().message().find("solver.starts: expected an integer"), std::string::npos);
  r = Parse(std::string(kMinimal) + "[constraints]\nu_m_max_V = nan\n");
  EXPECT_NE(r.status().message().find("constraints.u_m_max_V: must be finite"), std::string::npos);
  r = Parse("[identified.wing]\nC_L0 = 0.1\n");
  EXPECT_NE(r.status().message().find("missing key 'C_L1'"), std::string::npos)
      << r.status().message();
  r = Parse(std::string(kMinimal).substr(0, std::string(kMinimal).find("[identified.prop]")));
  EXPECT_NE(r.status().message().find("no prop parameters"), std::string::npos)
      << r.status().message();
  r = Parse("[identified\n");
  EXPECT_NE(r.status().message().find("s.toml:1:"), std::string::npos);
  r = Parse(std::string(kMinimal) + "[constraints]\nr_root_min_m = 0.29\n");
  EXPECT_NE(r.status().message().find("no wing fits"), std::string::npos) << r.status().message();
}

TEST(SettingsTest, ParametersFromSysidJsonFiles) {
  TempDir dir;
  // As `samara sysid wing --json` writes it: the covariance in its order.
  dir.Write("wing.json", R"({"C_L0": 0.11, "C_L1": 1.6, "C_D0": 0.05, "C_D1": 1.0,
    "C_L0_se": 0.01, "C_L1_se": 0.02, "C_D0_se": 0.003, "C_D1_se": 0.04,
    "covariance": [[1e-4, -1e-4, 0, 0], [-1e-4, 4e-4, 0, 0], [0, 0, 9e-6, 0], [0, 0, 0, 1.6e-3]],
    "covariance_order": ["C_L0", "C_L1", "C_D0", "C_D1"]})");
  dir.Write("prop.json", R"({"c1": 6e-8, "c2": 0.5, "c3": 2e-10, "kappa_p": 1.1, "c1_se": 1e-9,
    "radius": 0.021, "k_m": 7e-4, "R_m": 0.9})");
  dir.Write("motor.json", R"({"k_m": 6.6e-4, "R_m": 0.88, "k_m_se": 7e-6, "R_m_se": 0.01})");
  const std::string text =
      "[identified]\nwing_json = \"wing.json\"\nprop_json = \"prop.json\"\nmotor_json = "
      "\"motor.json\"\n";
  Result<DesignSettings> r = Parse(text, dir.path());
  ASSERT_TRUE(r.ok()) << r.status().message();
  const IdentifiedParameters& p = r->identified;
  EXPECT_DOUBLE_EQ(p.models.lift_drag.C_L0, 0.11);
  EXPECT_DOUBLE_EQ(p.covariance(0, 1), -1e-4);
  EXPECT_DOUBLE_EQ(p.covariance(3, 3), 1.6e-3);
  EXPECT_DOUBLE_EQ(p.models.propeller.c3, 2e-10);
  EXPECT_DOUBLE_EQ(p.models.propeller_radius_m, 0.021);
  EXPECT_DOUBLE_EQ(p.se(6), 1e-9);
  // The motor file wins over the motor the propeller was fitted with.
  EXPECT_DOUBLE_EQ(p.models.motor.k_m_V_s_per_rad, 6.6e-4);
  EXPECT_DOUBLE_EQ(p.se(5), 0.01);
  // A covariance in another order is put back in C_L0, C_L1, C_D0, C_D1 order.
  dir.Write("wing2.json", R"({"C_L0": 0.11, "C_L1": 1.6, "C_D0": 0.05, "C_D1": 1.0,
    "covariance": [[4e-4, 0, 0, 0], [0, 1e-4, 0, 0], [0, 0, 9e-6, 0], [0, 0, 0, 1.6e-3]],
    "covariance_order": ["C_L1", "C_L0", "C_D0", "C_D1"]})");
  DesignSettings s = *r;
  ASSERT_TRUE(ApplyIdentifiedJson(&s, "wing", dir.File("wing2.json")).ok());
  EXPECT_DOUBLE_EQ(s.identified.covariance(1, 1), 4e-4);
  EXPECT_DOUBLE_EQ(s.identified.covariance(0, 0), 1e-4);
  // A replay JSON holds the same objects.
  dir.Write("replay.json", R"({"wing": {"C_L0": 0.2, "C_L1": 1.5, "C_D0": 0.04, "C_D1": 1.2},
    "motor": {"k_m": 6.5e-4, "R_m": 0.8}, "prop": {"c1": 6e-8, "c2": 0.5, "c3": 2e-10,
    "kappa_p": 1.0, "radius": 0.02}})");
  Result<DesignSettings> rr = Parse("[identified]\nreplay_json = \"replay.json\"\n", dir.path());
  ASSERT_TRUE(rr.ok()) << rr.status().message();
  EXPECT_DOUBLE_EQ(rr->identified.models.lift_drag.C_L0, 0.2);
  EXPECT_DOUBLE_EQ(rr->identified.models.motor.R_m_ohm, 0.8);
}

TEST(SettingsTest, BadParameterFilesAreClearErrors) {
  TempDir dir;
  dir.Write("thrust_only.json", R"({"c1": 6e-8, "c2": 0.5, "radius": 0.02})");
  DesignSettings s = *Parse(kMinimal);
  Status st = ApplyIdentifiedJson(&s, "prop", dir.File("thrust_only.json"));
  EXPECT_NE(st.message().find("missing key 'c3'"), std::string::npos) << st.message();
  EXPECT_NE(st.message().find("fitted without torque"), std::string::npos);
  dir.Write("broken.json", "{\"k_m\": 1e-3,");
  st = ApplyIdentifiedJson(&s, "motor", dir.File("broken.json"));
  EXPECT_NE(st.message().find("not valid JSON"), std::string::npos);
  dir.Write("neg.json", R"({"k_m": -1e-3, "R_m": 0.9})");
  st = ApplyIdentifiedJson(&s, "motor", dir.File("neg.json"));
  EXPECT_NE(st.message().find("'k_m' must be positive"), std::string::npos) << st.message();
  EXPECT_EQ(ApplyIdentifiedJson(&s, "motor", dir.File("none.json")).code(), StatusCode::kNotFound);
  // A fit that did not identify is not a parameter set (every kind).
  dir.Write("unidentified.json",
            R"({"k_m": 1e-3, "k_m_se": null, "R_m": 0.9, "R_m_se": null, "converged": false,
                "reason": "voltage and current are collinear"})");
  st = ApplyIdentifiedJson(&s, "motor", dir.File("unidentified.json"));
  EXPECT_NE(
      st.message().find("did not identify (converged: false: voltage and current are collinear)"),
      std::string::npos)
      << st.message();
  dir.Write("unidentified_wing.json",
            R"({"C_L0": 1.5, "C_L1": 5, "C_D0": 0.1, "C_D1": 6, "converged": false})");
  st = ApplyIdentifiedJson(&s, "wing", dir.File("unidentified_wing.json"));
  EXPECT_NE(st.message().find("did not identify (converged: false)"), std::string::npos)
      << st.message();
  dir.Write("unidentified_replay.json",
            R"({"prop": {"c1": 6e-8, "c2": 0.5, "c3": 2e-10, "kappa_p": 1.2, "radius": 0.02,
                         "converged": false}})");
  st = ApplyIdentifiedJson(&s, "replay", dir.File("unidentified_replay.json"));
  EXPECT_NE(st.message().find("(prop): the fit did not identify"), std::string::npos)
      << st.message();
  dir.Write("identified.json", R"({"k_m": 1e-3, "R_m": 0.9, "converged": true})");
  EXPECT_TRUE(ApplyIdentifiedJson(&s, "motor", dir.File("identified.json")).ok());
  dir.Write("empty_replay.json", R"({"logs": []})");
  EXPECT_NE(
      ApplyIdentifiedJson(&s, "replay", dir.File("empty_replay.json")).message().find("holds no"),
      std::string::npos);
  Result<DesignSettings> twice =
      Parse("[identified]\nmotor_json = \"neg.json\"\n[identified.motor]\nk_m = 1\nR_m = 1\n",
            dir.path());
  EXPECT_NE(twice.status().message().find("given both as a table and as motor_json"),
            std::string::npos)
      << twice.status().message();
}

TEST(SettingsTest, DesignFilesFromTomlStationsOrGamma) {
  TempDir dir;
  dir.Write("d.toml", R"([design]
name = "rect"
r_m = 0.25
beta_deg = 20
r_root = 0.05
r_tip = 0.3
r = [0.05, 0.175, 0.3]
chord = [0.06, 0.06, 0.06]
)");
  Result<DesignFile> f = LoadDesignFile(dir.File("d.toml"));
  ASSERT_TRUE(f.ok()) << f.status().message();
  EXPECT_EQ(f->name, "rect");
  EXPECT_NEAR(f->design.beta_rad, 20 * M_PI / 180, 1e-15);
  EXPECT_LT(f->fit_error_m, 1e-12);
  EXPECT_NEAR(EvaluatePolynomial(f->design.gamma, 0.2), 0.06, 1e-12);
  dir.Write(
      "g.toml",
      "[design]\nr_m = 0.25\nbeta_deg = 20\nr_root = 0.05\nr_tip = 0.3\ngamma = [0.05, 0.1]\n");
  f = LoadDesignFile(dir.File("g.toml"));
  ASSERT_TRUE(f.ok());
  EXPECT_EQ(f->design.gamma.size(), 7u);
  EXPECT_DOUBLE_EQ(f->design.gamma[1], 0.1);
  dir.Write("bad.toml", "[design]\nr_m = 0.25\nbeta_deg = 20\nr_root = 0.05\nr_tip = 0.3\n");
  EXPECT_NE(
      LoadDesignFile(dir.File("bad.toml")).status().message().find("either gamma or the stations"),
      std::string::npos);
  dir.Write("d.json",
            R"({"r_m": 0.25, "beta_deg": 20, "r_root": 0.05, "r_tip": 0.3, "gamma": [0.05, 0.1]})");
  f = LoadDesignFile(dir.File("d.json"));
  ASSERT_TRUE(f.ok());
  EXPECT_DOUBLE_EQ(f->design.gamma[1], 0.1);
  dir.Write("nogamma.json", R"({"r_m": 0.25, "beta_deg": 20, "r_root": 0.05, "r_tip": 0.3})");
  EXPECT_NE(LoadDesignFile(dir.File("nogamma.json")).status().message().find("missing key 'gamma'"),
            std::string::npos);
}

}  // namespace
}  // namespace samara::design
