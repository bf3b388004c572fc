// Campaign plans: the shipped plans expand to the paper's campaigns, the
// resolved plan reads back alone, prompts follow the manual changes, and
// every error — unknown keys, missing values, impossible sequences, limits
// beyond the rig's — names file:line:column.
#include "lib/campaign/plan.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <set>
#include <string>

#include "lib/common/csv_reader.h"

namespace samara::campaign {
namespace {

const std::string kPlans = std::string(SAMARA_DATASETS_DIR) + "/plans/";
constexpr double kPi = std::numbers::pi;

Plan Load(const std::string& name) {
  Result<Plan> p = LoadPlan(kPlans + name);
  EXPECT_TRUE(p.ok()) << p.status().ToString();
  return p.ok() ? *p : Plan{};
}

TEST(ShippedPlans, WingCampaignIsThePapers29Configurations) {
  Plan p = Load("wing_campaign.toml");
  ASSERT_EQ(p.runs.size(), 29u);
  // docs/cli.md: w1 β 10–50° by 10, w2 5–45°, w3 10–50°, w4 0–40°, w5 10–50°, w6 15–45°.
  const std::vector<std::pair<std::string, std::vector<double>>> expected = {
      {"w1", {10, 20, 30, 40, 50}}, {"w2", {5, 15, 25, 35, 45}},  {"w3", {10, 20, 30, 40, 50}},
      {"w4", {0, 10, 20, 30, 40}},  {"w5", {10, 20, 30, 40, 50}}, {"w6", {15, 25, 35, 45}}};
  size_t k = 0;
  for (const auto& [wing, betas] : expected) {
    for (double b : betas) {
      const PlannedRun& r = p.runs.at(k++);
      EXPECT_EQ(r.kind, "wing");
      EXPECT_EQ(r.wing, wing);
      EXPECT_EQ(r.beta_deg, b);
      EXPECT_EQ(r.config, wing + "_b" + std::to_string(static_cast<int>(b)));
      EXPECT_EQ(r.repeats, 3);
      EXPECT_GE(r.steps.size(), 4u) << r.config;
      EXPECT_LE(r.steps.size(), 6u) << r.config;
      EXPECT_NEAR(r.steps.front().rate_rad_per_s, 2 * kPi, 1e-3) << r.config;
      EXPECT_NEAR(r.steps.back().rate_rad_per_s, 14 * kPi, 1e-3) << r.config;
      for (const PlanStep& s : r.steps) {
        EXPECT_EQ(s.measure_s, 20.0);
        EXPECT_FALSE(s.voltage_V.has_value());
      }
      EXPECT_GT(r.rest_s, 0.0);
      EXPECT_GT(r.end_rest_s, 0.0);
      EXPECT_NE(p.Wing(r.wing), nullptr);
    }
  }
  // The geometry is the `sysid wing --geometry` table, stations as in the CSV.
  EXPECT_EQ(std::filesystem::path(p.geometry_file).filename(), "geometry.csv");
  EXPECT_EQ(std::filesystem::path(p.geometry_file).parent_path().filename(), "wing");
  Result<CsvTable> csv =
      CsvTable::ReadFile(std::string(SAMARA_DATASETS_DIR) + "/sysid/wing/geometry.csv");
  ASSERT_TRUE(csv.ok());
  Result<std::vector<double>> r = csv->RequireColumn("r");
  ASSERT_TRUE(r.ok());
  size_t stations = 0;
  for (const auto& [name, w] : p.geometry) stations += w.r_m.size();
  EXPECT_EQ(stations, r->size());
  EXPECT_EQ(p.geometry.size(), 6u);
}

TEST(ShippedPlans, TareMotorAndPropCampaigns) {
  Plan tare = Load("tare_campaign.toml");
  ASSERT_EQ(tare.runs.size(), 1u);
  EXPECT_EQ(tare.runs[0].kind, "tare");
  EXPECT_EQ(tare.runs[0].steps.size(), 11u);
  for (const PlanStep& s : tare.runs[0].steps) EXPECT_FALSE(s.voltage_V.has_value());

  Plan motor = Load("motor_sweep.toml");
  ASSERT_EQ(motor.runs.size(), 3u);
  std::set<std::string> loads;
  for (const PlannedRun& r : motor.runs) {
    EXPECT_EQ(r.kind, "motor");
    loads.insert(r.load);
    EXPECT_EQ(motor.sim_loads.count(r.load), 1u);
    EXPECT_GE(r.steps.size(), 5u);
    EXPECT_NEAR(r.steps.front().voltage_V.value_or(-1), 0.1, 1e-12);
    EXPECT_NEAR(r.steps.back().voltage_V.value_or(-1), 3.0, 1e-12);
    for (const PlanStep& s : r.steps) EXPECT_EQ(s.rate_rad_per_s, 0.0);
  }
  EXPECT_EQ(loads.size(), 3u);

  Plan prop = Load("prop_campaign.toml");
  ASSERT_EQ(prop.runs.size(), 4u);
  EXPECT_EQ(prop.runs[0].kind, "tare");
  EXPECT_EQ(prop.runs[0].steps.size(), 11u);
  EXPECT_EQ(prop.runs[1].config, "static");
  EXPECT_EQ(prop.runs[1].steps.size(), 7u);
  for (const PlanStep& s : prop.runs[1].steps) EXPECT_EQ(s.rate_rad_per_s, 0.0);
  ASSERT_TRUE(prop.r_m_m.has_value());
  for (int i : {2, 3}) {
    const PlannedRun& r = prop.runs[i];
    EXPECT_EQ(r.kind, "prop");
    const double u = i == 2 ? 1.94 : 2.75;
    for (const PlanStep& s : r.steps) EXPECT_EQ(s.voltage_V.value_or(-1), u);
    // Free stream through the turntable rate: v_s = Ω r_m, up to ≈ 11 m/s.
    EXPECT_NEAR(r.steps.back().rate_rad_per_s * *prop.r_m_m, 11.0, 1e-9);
  }
}

TEST(ResolvedPlan, ReadsBackAloneToTheSameRuns) {
  for (const char* name :
       {"wing_campaign.toml", "tare_campaign.toml", "motor_sweep.toml", "prop_campaign.toml"}) {
    Plan p = Load(name);
    // No base folder, no geometry CSV: everything is in the text.
    Result<Plan> back = ParsePlan(p.resolved_toml, "resolved.toml", "/nonexistent");
    ASSERT_TRUE(back.ok()) << name << ": " << back.status().ToString() << "\n" << p.resolved_toml;
    EXPECT_EQ(PlanFingerprint(*back), PlanFingerprint(p)) << name;
    ASSERT_EQ(back->runs.size(), p.runs.size());
    for (size_t i = 0; i < p.runs.size(); ++i) {
      EXPECT_EQ(back->runs[i].config, p.runs[i].config);
      EXPECT_EQ(back->runs[i].prompt, p.runs[i].prompt);
    }
    for (const auto& [wing, w] : p.geometry) {
      ASSERT_NE(back->Wing(wing), nullptr);
      EXPECT_EQ(back->Wing(wing)->r_m, w.r_m);  // bit-exact
      EXPECT_EQ(back->Wing(wing)->chord_m, w.chord_m);
    }
    EXPECT_EQ(back->geometry_file, p.geometry_file);
    EXPECT_EQ(back->resolved_toml.empty(), false);
  }
}

TEST(PlanFingerprint, ChangesWithWhatTheRigDoesOnly) {
  const std::string base = R"([campaign]
name = "f"
[[configs]]
kind = "tare"
rates_rad_per_s = [4.0, 8.0]
)";
  Result<Plan> a = ParsePlan(base, "a.toml", "");
  Result<Plan> b = ParsePlan("# a comment\n" + base, "b.toml", "");
  Result<Plan> c = ParsePlan(base.substr(0, base.size() - 12) + "[4.0, 9.0]\n", "c.toml", "");
  ASSERT_TRUE(a.ok() && b.ok() && c.ok()) << c.status().ToString();
  EXPECT_EQ(PlanFingerprint(*a), PlanFingerprint(*b));
  EXPECT_NE(PlanFingerprint(*a), PlanFingerprint(*c));
}

TEST(Prompts, FollowTheManualChanges) {
  Plan p = Load("wing_campaign.toml");
  EXPECT_EQ(p.runs[0].prompt, "Mount wing w1 and set the pitch jig to 10°");
  EXPECT_EQ(p.runs[1].prompt, "Set the pitch jig to 20° (wing w1)");
  EXPECT_EQ(p.runs[5].prompt, "Mount wing w2 and set the pitch jig to 5°");
  EXPECT_EQ(p.runs[1].setup, "Mount wing w1 and set the pitch jig to 20°");
  EXPECT_EQ(p.CountPrompts(), 29);
  Plan prop = Load("prop_campaign.toml");
  EXPECT_EQ(prop.runs[0].prompt, "Remove the propellers: the platform spins alone (tare)");
  EXPECT_EQ(prop.runs[1].prompt, "Fit the propellers (prop20) on the platform");
  EXPECT_EQ(prop.runs[2].prompt, "");  // same propellers
  Plan motor = Load("motor_sweep.toml");
  EXPECT_EQ(motor.runs[1].prompt,
            "Fit propeller load p090 on the motor and aim the tachometer at it");
  Result<Plan> hil = ParsePlan(
      "[campaign]\nname = \"h\"\n[[configs]]\nkind = \"hil\"\nrate_rad_per_s = 18.8\n"
      "voltages_V = [2.53]\nprompt = \"Mount the robot, battery disconnected\"\n",
      "h.toml", "");
  ASSERT_TRUE(hil.ok()) << hil.status().ToString();
  EXPECT_EQ(hil->runs[0].prompt, "Mount the robot, battery disconnected");
  EXPECT_EQ(hil->runs[0].setup, "Mount the robot on the turntable");
}

// ---------------------------------------------------------------- errors

std::string Geometry() {
  static const std::string path = [] {
    // One file per process: ctest runs this binary's tests in parallel.
    const std::string p =
        ::testing::TempDir() + "/plan_test_geometry." + std::to_string(::getpid()) + ".csv";
    std::ofstream(p) << "wing,r,chord\nw1,0.03,0.04\nw1,0.18,0.09\nw2,0.03,0.06\nw2,0.16,0.01\n";
    return p;
  }();
  return path;
}

// The error of `text` (as plan.toml) must start with "plan.toml:L:C: " and
// hold `fragment`.
void ExpectError(const std::string& text, int line, int column, const std::string& fragment) {
  Result<Plan> p = ParsePlan(text, "plan.toml", "");
  ASSERT_FALSE(p.ok()) << "accepted:\n" << text;
  const std::string where =
      "plan.toml:" + std::to_string(line) + ":" + std::to_string(column) + ": ";
  EXPECT_EQ(p.status().message().rfind(where, 0), 0u)
      << p.status().message() << "\nexpected at " << where;
  EXPECT_NE(p.status().message().find(fragment), std::string::npos) << p.status().message();
}

const std::string kHead = "[campaign]\nname = \"t\"\n";  // lines 1–2

TEST(PlanErrors, SyntaxError) { ExpectError(kHead + "[[configs]\n", 3, 11, "expected ']'"); }

TEST(PlanErrors, UnknownKeys) {
  ExpectError(kHead + "[[configs]]\nkind = \"tare\"\nrates_rad_per_s = [1.0]\nmesure_s = 3\n", 6,
              12, "configs[0].mesure_s: unknown key");
  ExpectError(
      kHead + "[defaults]\nwing = \"w1\"\n[[configs]]\nkind = \"tare\"\nrates_rad_per_s = [1.0]\n",
      4, 8, "defaults.wing: unknown key");
  ExpectError(kHead + "[schedule]\nrest_s = 1\n", 3, 1, "schedule: unknown key");
  ExpectError(
      "[campaign]\nname = \"t\"\nseed = 3\n[[configs]]\nkind = \"tare\"\nrates_rad_per_s = [1.0]\n",
      3, 8, "campaign.seed: unknown key");
  ExpectError(
      kHead + "[settle]\ntimeout = 3\n[[configs]]\nkind = \"tare\"\nrates_rad_per_s = [1.0]\n", 4,
      11, "settle.timeout: unknown key");
  ExpectError(
      kHead + "[[configs]]\nkind = \"tare\"\n[[configs.steps]]\nrate_rad_per_s = 1.0\nvolts = 2\n",
      7, 9, "configs[0].steps[0].volts: unknown key");
}

TEST(PlanErrors, MissingValues) {
  ExpectError(
      "[campaign]\ndescription = \"x\"\n[[configs]]\nkind = \"tare\"\nrates_rad_per_s = [1.0]\n", 1,
      1, "missing key 'name'");
  ExpectError(kHead + "[[configs]]\nrates_rad_per_s = [1.0]\n", 3, 1, "missing key 'kind'");
  ExpectError(kHead + "[[configs]]\nkind = \"tare\"\n", 3, 1, "no setpoints");
  ExpectError(kHead + "geometry = \"" + Geometry() +
                  "\"\n[[configs]]\nkind = \"wing\"\nbeta_deg = 10\n"
                  "rates_rad_per_s = [1.0]\n",
              4, 1, "missing key 'wing'");
  ExpectError(kHead + "geometry = \"" + Geometry() +
                  "\"\n[[configs]]\nkind = \"wing\"\nwing = \"w1\"\n"
                  "rates_rad_per_s = [1.0]\n",
              4, 1, "missing key 'beta_deg'");
  ExpectError(kHead + "[[configs]]\nkind = \"motor\"\nvoltages_V = [1.0]\n", 3, 1,
              "missing key 'load'");
  ExpectError(kHead +
                  "[sim.loads.p1]\nc1 = 1e-8\nc2 = 0.5\nc3 = 1e-10\nkappa_p = 1\n[[configs]]\nkind "
                  "= \"motor\"\n"
                  "load = \"p1\"\nvoltages_V = [1.0]\n",
              3, 1, "missing key 'r_p'");
  ExpectError(
      kHead +
          "[[configs]]\nkind = \"wing\"\nwing = \"w1\"\nbeta_deg = 10\nrates_rad_per_s = [1.0]\n",
      5, 8, "needs the wing geometry");
  ExpectError(
      kHead + "[[configs]]\nkind = \"prop\"\nvoltage_V = 1.9\nfree_stream_m_per_s = [1.0]\n", 6, 23,
      "[campaign] r_m");
  ExpectError(kHead, 1, 1, "no [[configs]]");
}

TEST(PlanErrors, BadValues) {
  ExpectError(kHead + "[[configs]]\nkind = \"spin\"\nrates_rad_per_s = [1.0]\n", 4, 8,
              "unknown run kind 'spin'");
  ExpectError(kHead + "[[configs]]\nkind = \"tare\"\nrates_rad_per_s = [1.0, -2.0]\n", 5, 25,
              "is negative");
  ExpectError(kHead + "[[configs]]\nkind = \"tare\"\nrates_rad_per_s = [1.0, \"x\"]\n", 5, 25,
              "expected a number");
  ExpectError(kHead + "[[configs]]\nkind = \"tare\"\nrates_rad_per_s = []\n", 5, 19, "empty list");
  ExpectError(kHead + "[[configs]]\nkind = \"tare\"\nrates_rad_per_s = [1.0]\nrepeats = 0\n", 6, 11,
              "must be in [1, 1000]");
  ExpectError(kHead + "[[configs]]\nkind = \"tare\"\nrates_rad_per_s = [1.0]\nmeasure_s = 0\n", 6,
              13, "must be >");
  ExpectError(
      kHead + "[[configs]]\nkind = \"tare\"\nconfig = \"tare/1\"\nrates_rad_per_s = [1.0]\n", 5, 10,
      "config id 'tare/1'");
  ExpectError(kHead + "geometry = \"" + Geometry() +
                  "\"\n[[configs]]\nkind = \"wing\"\nwing = \"w1\"\n"
                  "beta_deg = [10, 95]\nrates_rad_per_s = [1.0]\n",
              7, 17, "outside [0, 90]");
  ExpectError(
      kHead +
          "[settle]\nmode = \"eyeball\"\n[[configs]]\nkind = \"tare\"\nrates_rad_per_s = [1.0]\n",
      4, 8, "expected \"detect\"");
  ExpectError(kHead + "r_m = -1\n[[configs]]\nkind = \"tare\"\nrates_rad_per_s = [1.0]\n", 3, 7,
              "must be >");
}

TEST(PlanErrors, ImpossibleSequences) {
  const std::string geo = kHead + "geometry = \"" + Geometry() + "\"\n";  // lines 1–3
  ExpectError(
      geo + "[[configs]]\nkind = \"wing\"\nwing = \"w9\"\nbeta_deg = 10\nrates_rad_per_s = [1.0]\n",
      6, 8, "wing 'w9' is not in the geometry (w1, w2");
  ExpectError(geo +
                  "[[configs]]\nkind = \"wing\"\nwing = \"w1\"\nbeta_deg = [10, "
                  "10]\nrates_rad_per_s = [1.0]\n",
              7, 17, "pitch 10° twice");
  ExpectError(
      geo +
          "[[configs]]\nkind = \"wing\"\nwing = \"w1\"\nbeta_deg = 10\nrates_rad_per_s = [1.0]\n"
          "[[configs]]\nkind = \"wing\"\nwing = \"w1\"\nbeta_deg = 10\nrates_rad_per_s = [2.0]\n",
      12, 12, "config 'w1_b10' is already planned (plan.toml:7:12");
  ExpectError(geo +
                  "[[configs]]\nkind = \"wing\"\nwing = \"w1\"\nbeta_deg = 10\nrates_rad_per_s = "
                  "[1.0]\nvoltage_V = 2\n",
              9, 13, "a wing run drives no motor");
  ExpectError(kHead + "[[configs]]\nkind = \"tare\"\nrates_rad_per_s = [1.0]\nvoltage_V = 2\n", 6,
              13, "without propellers driven");
  ExpectError(
      kHead +
          "[[configs]]\nkind = \"motor\"\nload = \"p\"\nrate_rad_per_s = 3\nvoltages_V = [1.0]\n",
      6, 18, "the turntable stays at rest");
  ExpectError(kHead + "[[configs]]\nkind = \"tare\"\nrates_rad_per_s = [1.0]\nvoltages_V = [1.0]\n",
              6, 14, "a second list of setpoints");
  ExpectError(kHead + "[[configs]]\nkind = \"prop\"\nvoltages_V = [1.0]\nvoltage_V = 2\n", 6, 13,
              "set by configs[0].voltages_V");
  ExpectError(kHead +
                  "[settle]\ntimeout_s = 4\n[[configs]]\nkind = \"tare\"\nsettle_s = "
                  "5\nrates_rad_per_s = [1.0]\n",
              8, 20, "longer than [settle] timeout_s");
  ExpectError(
      kHead + "[[configs]]\nkind = \"motor\"\nload = \"a\"\nloads = [\"b\"]\nvoltages_V = [1.0]\n",
      6, 9, "load or loads, not both");
  ExpectError(
      kHead +
          "[sim.loads.p2]\nc1 = 1e-8\nc2 = 0.5\nc3 = 1e-10\nkappa_p = 1\nr_p = 0.02\n[[configs]]\n"
          "kind = \"motor\"\nload = \"p1\"\nvoltages_V = [1.0]\n",
      3, 1, "no motor run fits load 'p2'");
  ExpectError(kHead + "[[configs]]\nkind = \"tare\"\nbeta_deg = 3\nrates_rad_per_s = [1.0]\n", 5,
              12, "does not apply to a tare run");
  ExpectError(kHead +
                  "geometry = \"no_such_geometry.csv\"\n[[configs]]\nkind = "
                  "\"tare\"\nrates_rad_per_s = [1.0]\n",
              3, 12, "geometry:");
}

TEST(PlanErrors, GeometryCsvErrorsNameTheCsvLine) {
  const std::string bad =
      ::testing::TempDir() + "/" + std::to_string(::getpid()) + "_plan_test_bad_geometry.csv";
  std::ofstream(bad) << "wing,r,chord\nw1,0.03,0.04\nw1,0.02,0.09\n";
  Result<Plan> p = ParsePlan(
      kHead + "geometry = \"" + bad + "\"\n[[configs]]\nkind = \"tare\"\nrates_rad_per_s = [1]\n",
      "plan.toml", "");
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.status().message().find(
                "plan_test_bad_geometry.csv:3: column 'r': 0.02 m is not beyond the previous"),
            std::string::npos)
      << p.status().message();
}

// ------------------------------------------------------- against the rig

RigCapabilities Rig() {
  RigCapabilities r;
  r.source = "rig.toml";
  r.max_turntable_rate_rad_per_s = 40.0;
  r.max_turntable_accel_rad_per_s2 = 10.0;
  r.max_supply_voltage_V = 3.0;
  r.max_supply_current_A = 2.0;
  r.turntable = r.supply = r.power = r.tachometer = true;
  return r;
}

void ExpectRigError(const std::string& text, const RigCapabilities& rig, int line, int column,
                    const std::string& fragment) {
  Result<Plan> p = ParsePlan(text, "plan.toml", "");
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  Status s = CheckPlanAgainstRig(*p, rig);
  ASSERT_FALSE(s.ok()) << "accepted:\n" << text;
  const std::string where =
      "plan.toml:" + std::to_string(line) + ":" + std::to_string(column) + ": ";
  EXPECT_EQ(s.message().rfind(where, 0), 0u) << s.message() << "\nexpected at " << where;
  EXPECT_NE(s.message().find(fragment), std::string::npos) << s.message();
}

TEST(PlanAgainstRig, LimitsBeyondTheRigs) {
  ExpectRigError(
      kHead + "[[configs]]\nkind = \"tare\"\nsettle_s = 10\nrates_rad_per_s = [10.0, 45.0]\n",
      Rig(), 6, 26, "exceeds rig.toml's limits.max_turntable_rate_rad_per_s = 40");
  ExpectRigError(kHead + "[[configs]]\nkind = \"prop\"\nvoltages_V = [1.0, 3.5]\n", Rig(), 5, 20,
                 "exceeds rig.toml's limits.max_supply_voltage_V = 3");
  ExpectRigError(
      kHead + "[[configs]]\nkind = \"prop\"\ncurrent_limit_A = 2.5\nvoltages_V = [1.0]\n", Rig(), 3,
      1, "current_limit_A = 2.5 A exceeds");
  // 0 → 30 rad/s at 10 rad/s² takes 3 s.
  ExpectRigError(kHead + "[[configs]]\nkind = \"tare\"\nsettle_s = 2\nrates_rad_per_s = [30.0]\n",
                 Rig(), 6, 20, "shorter than the 3.00 s ramp");
  // A repeat ramps from the last rate back to the first.
  ExpectRigError(kHead +
                     "[[configs]]\nkind = \"tare\"\nrepeats = 2\nsettle_s = 1.5\nrates_rad_per_s = "
                     "[10.0, 20.0, 30.0]\n",
                 Rig(), 7, 20, "on a repeat");
  RigCapabilities no_current = Rig();
  no_current.max_supply_current_A = 0.0;
  ExpectRigError(kHead + "[[configs]]\nkind = \"prop\"\nvoltages_V = [1.0]\n", no_current, 5, 15,
                 "current limit of 0 A");
  ExpectRigError(kHead +
                     "[[configs]]\nkind = \"tare\"\nsettle_s = 10\nrates_rad_per_s = [10.0, 60.0]\n"
                     "[[configs]]\nkind = \"tare\"\nrates_rad_per_s = [1.0]\n",
                 Rig(), 6, 26, "max_turntable_rate");
}

TEST(PlanAgainstRig, DevicesAndPayloadTheRigLacks) {
  RigCapabilities r = Rig();
  r.turntable = false;
  ExpectRigError(kHead + "[[configs]]\nkind = \"tare\"\nrates_rad_per_s = [1.0]\n", r, 3, 1,
                 "has no turntable");
  r = Rig();
  r.supply = false;
  ExpectRigError(kHead + "[[configs]]\nkind = \"prop\"\nvoltages_V = [1.0]\n", r, 3, 1,
                 "has no supply");
  r = Rig();
  r.tachometer = false;
  ExpectRigError(kHead + "[[configs]]\nkind = \"motor\"\nload = \"p\"\nvoltages_V = [1.0]\n", r, 3,
                 1, "no tachometer");
  r = Rig();
  r.sim_payload = "wing";
  ExpectRigError(kHead + "[[configs]]\nkind = \"tare\"\nrates_rad_per_s = [1.0]\n", r, 3, 1,
                 "needs [sim] payload = \"prop\"");
  r.sim_payload = "prop";
  ExpectRigError(kHead + "[[configs]]\nkind = \"motor\"\nload = \"p\"\nvoltages_V = [1.0]\n", r, 3,
                 1, "[sim.loads.p]");
}

TEST(PlanAgainstRig, ShippedPlansFitTheirRigs) {
  // The limits of the shipped simulated rigs (datasets/rigs/).
  RigCapabilities wing = Rig();
  wing.max_turntable_rate_rad_per_s = 47.2;
  wing.max_supply_voltage_V = wing.max_supply_current_A = 0.0;
  wing.sim_payload = "wing";
  EXPECT_TRUE(CheckPlanAgainstRig(Load("wing_campaign.toml"), wing).ok());
  RigCapabilities prop = Rig();
  prop.max_turntable_rate_rad_per_s = 45.0;
  prop.max_supply_current_A = 4.5;
  prop.sim_payload = "prop";
  Status s = CheckPlanAgainstRig(Load("prop_campaign.toml"), prop);
  EXPECT_TRUE(s.ok()) << s.ToString();
  EXPECT_TRUE(CheckPlanAgainstRig(Load("tare_campaign.toml"), prop).ok());
}

TEST(HilPlans, ShippedSessionIsThePapersThreeTrialsAndARateSweep) {
  Plan p = Load("hil_session.toml");
  ASSERT_TRUE(p.hil.has_value());
  EXPECT_DOUBLE_EQ(p.hil->mass_kg, 0.034);
  EXPECT_DOUBLE_EQ(p.hil->force_tolerance_fraction, 0.05);
  EXPECT_DOUBLE_EQ(p.hil->yaw_torque_tolerance_Nm, 0.005);
  EXPECT_NEAR(p.hil->weight_N(), 0.034 * 9.80665, 1e-15);
  ASSERT_EQ(p.runs.size(), 2u);
  EXPECT_EQ(p.runs[0].kind, "hil");
  EXPECT_EQ(p.runs[0].repeats, 3);
  ASSERT_EQ(p.runs[0].steps.size(), 1u);
  EXPECT_DOUBLE_EQ(p.runs[0].steps[0].rate_rad_per_s, 18.8);
  EXPECT_DOUBLE_EQ(*p.runs[0].steps[0].voltage_V, 2.53);
  EXPECT_DOUBLE_EQ(p.runs[0].steps[0].measure_s, 30.0);
  EXPECT_EQ(p.runs[1].steps.size(), 4u);
  // The resolved plan keeps [hil]: a log replays with the robot's mass.
  Result<Plan> back = ParsePlan(p.resolved_toml, "resolved.toml", "");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ASSERT_TRUE(back->hil.has_value());
  EXPECT_DOUBLE_EQ(back->hil->mass_kg, 0.034);
  EXPECT_DOUBLE_EQ(*back->hil->hover_rate_rad_per_s, 18.8);
  RigCapabilities hil = Rig();
  hil.max_turntable_rate_rad_per_s = 25.0;
  hil.max_supply_voltage_V = 3.0;
  hil.max_supply_current_A = 3.2;
  hil.sim_payload = "hil";
  Status s = CheckPlanAgainstRig(p, hil);
  EXPECT_TRUE(s.ok()) << s.ToString();
}

TEST(HilPlans, HilTableErrors) {
  const std::string run =
      "[[configs]]\nkind = \"hil\"\nrates_rad_per_s = [18.8]\nvoltage_V = 2.53\n";
  ExpectError(kHead + "[hil]\nmas_kg = 0.034\n" + run, 4, 10, "hil.mas_kg: unknown key");
  ExpectError(kHead + "[hil]\nforce_tolerance_fraction = 0.1\n" + run, 3, 1,
              "missing key 'mass_kg'");
  ExpectError(kHead + "[hil]\nmass_kg = 0\n" + run, 4, 11, "hil.mass_kg");
  ExpectError(kHead + "[hil]\nmass_kg = 0.034\n[[configs]]\nkind = \"tare\"\n"
                      "rates_rad_per_s = [5.0]\n",
              3, 1, "the plan has no hil run");
  ExpectError(kHead + "[hil]\nmass_kg = 0.034\nhover_rate_rad_per_s = 20.0\n" + run, 3, 1,
              "no hil step has the hover setpoint");
  Result<Plan> ok = ParsePlan(kHead + "[hil]\nmass_kg = 0.034\n" + run, "plan.toml", "");
  ASSERT_TRUE(ok.ok()) << ok.status().ToString();
  EXPECT_FALSE(ok->hil->hover_rate_rad_per_s.has_value());
  EXPECT_DOUBLE_EQ(ok->hil->gravity_m_per_s2, 9.80665);
}

}  // namespace
}  // namespace samara::campaign
