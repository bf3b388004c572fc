// End-to-end tests of `samara design`: the built CLI on the shipped
// settings (datasets/design) and on variations of them written here.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <regex>

#include "test/apps/sysid/cli_runner.h"
#include "test/support/png_check.h"

namespace samara::testing {
namespace {

const std::string kDatasets = SAMARA_DATASETS_DIR;
const std::string kPaper = kDatasets + "/design/paper.toml";

// The shipped settings with a smaller search (the tests check behaviour;
// the full search is checked once, and timed by the benchmark).
std::string FastSettings(const TempDir& dir, const std::string& extra_replacements = "") {
  std::string text = ReadWholeFile(kPaper);
  text = std::regex_replace(text, std::regex("\nstarts = 12"), "\nstarts = 4");
  text =
      std::regex_replace(text, std::regex("\nnelder_mead_starts = 3"), "\nnelder_mead_starts = 1");
  text = std::regex_replace(text, std::regex("\nsweep_points = 9"), "\nsweep_points = 4");
  if (!extra_replacements.empty())
    text = std::regex_replace(text, std::regex("\npayload_g = 0.0"), extra_replacements);
  return dir.Write("settings.toml", text);
}

TEST(DesignCliTest, OptimizesThePaperSettings) {
  TempDir dir;
  const CliRun run = RunCli({"design", kPaper, "--json", dir.File("opt.json")}, dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_TRUE(run.err.empty()) << run.err;
  EXPECT_NE(run.out.find("samara design: optimum for"), std::string::npos);
  EXPECT_NE(run.out.find("SLSQP"), std::string::npos);
  EXPECT_NE(run.out.find("Nelder-Mead"), std::string::npos);
  EXPECT_NE(run.out.find("stability (Eq. 13)"), std::string::npos);
  const nlohmann::json j = ReadJson(dir.File("opt.json"));
  EXPECT_LE(j["max_violation"].get<double>(), 1e-6);
  EXPECT_LE(j["r_tip"].get<double>(), 0.3 * (1 + 1e-6));
  EXPECT_LE(j["r_m"].get<double>(), 0.3 * (1 + 1e-6));
  EXPECT_GE(j["aspect_ratio"].get<double>(), 3.5 * (1 - 1e-6));
  for (const auto& c : j["constraints"]) EXPECT_GE(c["relative"].get<double>(), -1e-6) << c["name"];
  EXPECT_EQ(j["methods"]["nelder_mead"]["runs"].size(), 3u);
  EXPECT_GT(j["power_W"].get<double>(), 0.0);
  EXPECT_EQ(j["paper"]["power_W"], 3.48);
}

TEST(DesignCliTest, EvaluateOfTheOptimumGivesTheOptimumsFigures) {
  TempDir dir;
  const std::string settings = FastSettings(dir);
  ASSERT_EQ(RunCli({"design", settings, "--json", dir.File("opt.json")}, dir).exit_code, 0);
  const CliRun ev = RunCli(
      {"design", settings, "--evaluate", dir.File("opt.json"), "--json", dir.File("eval.json")},
      dir);
  ASSERT_EQ(ev.exit_code, 0) << ev.err;
  // The design is named by the JSON's own "name".
  EXPECT_NE(ev.out.find("evaluated 'optimum'"), std::string::npos) << ev.out;
  const nlohmann::json a = ReadJson(dir.File("opt.json")), b = ReadJson(dir.File("eval.json"));
  for (const char* key :
       {"power_W", "u_m", "omega", "mass_kg", "aspect_ratio", "r_m", "beta_deg"}) {
    EXPECT_NEAR(b[key].get<double>(), a[key].get<double>(), 1e-9 * std::abs(a[key].get<double>()))
        << key;
  }
  EXPECT_EQ(b["mode"], "evaluate");
  EXPECT_EQ(b["alpha_deg"], a["alpha_deg"]);
  EXPECT_EQ(b["mass_breakdown"], a["mass_breakdown"]);
  EXPECT_EQ(b["stability"]["margin_1_m"], a["stability"]["margin_1_m"]);
}

TEST(DesignCliTest, EvaluatesThePrototypeDesign) {
  TempDir dir;
  const CliRun ev = RunCli({"design", FastSettings(dir), "--evaluate",
                            kDatasets + "/design/prototype.toml", "--json", dir.File("p.json")},
                           dir);
  ASSERT_EQ(ev.exit_code, 0) << ev.err;
  const nlohmann::json j = ReadJson(dir.File("p.json"));
  EXPECT_DOUBLE_EQ(j["r_m"].get<double>(), 0.247);
  EXPECT_NEAR(j["beta_deg"].get<double>(), 19.5, 1e-12);
  EXPECT_TRUE(j["feasible"].get<bool>());
  EXPECT_GT(j["fit_error_m"].get<double>(), 0.0);
}

TEST(DesignCliTest, ReportHasFiguresThatAreDrawnAndKeepsThemWithoutForce) {
  TempDir dir;
  const std::string settings = FastSettings(dir);
  const std::string out = dir.File("report");
  const CliRun run = RunCli({"design", settings, "--report", out}, dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("(6 figures)"), std::string::npos) << run.out;
  const std::string html = ReadWholeFile(out + "/report.html");
  const std::pair<const char*, std::pair<int, int>> figures[] = {{"planform", {800, 420}},
                                                                 {"alpha", {800, 500}},
                                                                 {"lift", {800, 500}},
                                                                 {"power_vs_voltage", {800, 500}},
                                                                 {"power_near_design", {800, 600}},
                                                                 {"stability_margins", {800, 500}}};
  for (const auto& [stem, size] : figures) {
    std::string why;
    EXPECT_TRUE(PngLooksDrawn(out + "/" + stem + ".png", size.first, size.second, 0.02, &why))
        << why;
    EXPECT_TRUE(std::filesystem::exists(out + "/" + stem + ".svg")) << stem;
    EXPECT_NE(html.find(std::string("src=\"") + stem + ".png\""), std::string::npos) << stem;
  }
  EXPECT_NE(html.find("The design against the paper"), std::string::npos);
  EXPECT_NE(html.find("Why the numbers differ"), std::string::npos);
  // A second run keeps everything unless --force.
  const std::string before = ReadWholeFile(out + "/alpha.png");
  const CliRun again = RunCli({"design", settings, "--report", out}, dir);
  EXPECT_EQ(again.exit_code, 1);
  EXPECT_NE(again.err.find("exists; pass --force"), std::string::npos) << again.err;
  EXPECT_EQ(ReadWholeFile(out + "/alpha.png"), before);
  EXPECT_EQ(RunCli({"design", settings, "--report", out, "--force"}, dir).exit_code, 0);
}

TEST(DesignCliTest, TheReportNeverReplacesAnInput) {
  TempDir dir;
  const std::string out = dir.File("report");
  std::filesystem::create_directory(out);
  // The settings saved as the report's page name, inside the report folder.
  std::string text = ReadWholeFile(FastSettings(dir));
  const std::string settings = out + "/report.html";
  dir.Write("report/report.html", text);
  for (bool force : {false, true}) {
    std::vector<std::string> args = {"design", settings, "--report", out};
    if (force) args.push_back("--force");
    const CliRun run = RunCli(args, dir);
    EXPECT_EQ(run.exit_code, 1) << run.err;
    EXPECT_NE(run.err.find("is an input of this command"), std::string::npos) << run.err;
    EXPECT_EQ(ReadWholeFile(settings), text);
  }
  EXPECT_FALSE(std::filesystem::exists(out + "/alpha.png"));
}

TEST(DesignCliTest, InfeasibleSettingsGetOneClearMessage) {
  TempDir dir;
  const std::string settings = FastSettings(dir, "\npayload_g = 200.0");
  const CliRun run = RunCli({"design", settings, "--json", dir.File("x.json")}, dir);
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_EQ(Lines(run.err).size(), 1u) << run.err;
  EXPECT_NE(run.err.find("infeasible"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("235.4 g vehicle"), std::string::npos) << run.err;
  EXPECT_TRUE(run.out.empty()) << run.out;
  EXPECT_FALSE(std::filesystem::exists(dir.File("x.json")));
}

TEST(DesignCliTest, BadInputsAreOneLineWithTheirPlace) {
  TempDir dir;
  std::string text = ReadWholeFile(kPaper);
  text = std::regex_replace(text, std::regex("\nglue_g = 0.4"), "\nglue_grams = 0.4");
  const std::string bad = dir.Write("bad.toml", text);
  CliRun run = RunCli({"design", bad}, dir);
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_TRUE(std::regex_search(
      run.err, std::regex("bad.toml:[0-9]+:[0-9]+: vehicle.glue_grams: unknown key")))
      << run.err;
  EXPECT_EQ(Lines(run.err).size(), 1u);
  run = RunCli({"design", dir.File("missing.toml")}, dir);
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find("missing.toml"), std::string::npos);
  run = RunCli({"design"}, dir);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("SETTINGS is required"), std::string::npos) << run.err;
  run = RunCli({"design", FastSettings(dir), "--evaluate", dir.File("nothing.toml")}, dir);
  EXPECT_EQ(run.exit_code, 1);
  // The JSON output never replaces an input.
  const std::string settings = FastSettings(dir);
  const std::string before = ReadWholeFile(settings);
  run = RunCli({"design", settings, "--json", settings}, dir);
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find("is the same file as the input"), std::string::npos) << run.err;
  EXPECT_EQ(ReadWholeFile(settings), before);
}

// Parameters straight from `samara sysid wing --json` and `sysid motor --json`.
TEST(DesignCliTest, ParametersFromSysidJson) {
  TempDir dir;
  ASSERT_EQ(RunCli({"sysid", "wing", "--coeffs", kDatasets + "/sysid/wing/coeffs.csv", "--geometry",
                    kDatasets + "/sysid/wing/geometry.csv", "--json", dir.File("wing.json")},
                   dir)
                .exit_code,
            0);
  ASSERT_EQ(RunCli({"sysid", "motor", "--input", kDatasets + "/sysid/motor/motor.csv", "--json",
                    dir.File("motor.json")},
                   dir)
                .exit_code,
            0);
  const CliRun run = RunCli({"design", FastSettings(dir), "--wing", dir.File("wing.json"),
                             "--motor", dir.File("motor.json"), "--json", dir.File("d.json")},
                            dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json w = ReadJson(dir.File("wing.json")), m = ReadJson(dir.File("motor.json"));
  const nlohmann::json d = ReadJson(dir.File("d.json"));
  EXPECT_EQ(d["C_L0"], w["C_L0"]);
  EXPECT_EQ(d["C_D1"], w["C_D1"]);
  EXPECT_EQ(d["motor"]["k_m"], m["k_m"]);
  EXPECT_EQ(d["motor"]["R_m"], m["R_m"]);
  const std::string sources = d["parameter_sources"].dump();
  EXPECT_NE(sources.find("wing.json"), std::string::npos);
  EXPECT_NE(sources.find("motor.json"), std::string::npos);
  // The SEs carried over (C_L0's from the fit, not the settings').
  for (const auto& p : d["sensitivity"]["parameters"]) {
    if (p["name"] == "C_L0") {
      EXPECT_EQ(p["se"], w["C_L0_se"]);
    }
  }
}

}  // namespace
}  // namespace samara::testing
