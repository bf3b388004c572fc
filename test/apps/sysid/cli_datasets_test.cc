// Every identification run by the CLI on the shipped example datasets
// (datasets/sysid/) recovers the truth they were made from (truth.json,
// the same values as the folders' READMEs) within 3 reported standard
// errors.
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "test/apps/sysid/cli_runner.h"

namespace samara::testing {
namespace {

using nlohmann::json;

const std::string kSysid = std::string(SAMARA_DATASETS_DIR) + "/sysid";

class CliDatasetsTest : public ::testing::Test {
 protected:
  void SetUp() override { truth_ = ReadJson(kSysid + "/truth.json"); }

  json RunOk(std::vector<std::string> args) {
    args.push_back("--json");
    args.push_back(dir_.File("out.json"));
    args.push_back("--force");  // each run replaces the previous out.json
    const CliRun run = RunCli(args, dir_);
    EXPECT_EQ(run.exit_code, 0) << run.err;
    EXPECT_EQ(run.err, "");
    return run.exit_code == 0 ? ReadJson(dir_.File("out.json")) : json::object();
  }

  // |estimate − truth| ≤ 3 SE, with a positive SE.
  static void ExpectWithin3Se(const json& fit, const std::string& key, double truth,
                              const std::string& where = "") {
    ASSERT_TRUE(fit.contains(key) && fit.contains(key + "_se")) << key << " " << where;
    const double value = fit[key].get<double>(), se = fit[key + "_se"].get<double>();
    EXPECT_GT(se, 0.0) << key << " " << where;
    EXPECT_LE(std::abs(value - truth), 3.0 * se)
        << key << " " << where << ": " << value << " ± " << se << " vs truth " << truth;
  }

  TempDir dir_;
  json truth_;
};

TEST_F(CliDatasetsTest, CtcqRecoversTheModelCoefficientsOfAll29Configurations) {
  const json fit = RunOk({"sysid", "ctcq", "--points", kSysid + "/wing/points.csv"});
  const json& configs = truth_["wing"]["configs"];
  ASSERT_EQ(fit["configs"].size(), 29u);
  ASSERT_EQ(configs.size(), 29u);
  for (std::size_t i = 0; i < configs.size(); ++i) {
    const json& f = fit["configs"][i];
    EXPECT_EQ(f["config"], configs[i]["config"]);
    EXPECT_EQ(f["beta_deg"].get<double>(), configs[i]["beta_deg"].get<double>());
    EXPECT_EQ(f["n"], 15);
    const std::string where = configs[i]["config"];
    ExpectWithin3Se(f, "C_T", configs[i]["C_T"].get<double>(), where);
    ExpectWithin3Se(f, "C_Q", configs[i]["C_Q"].get<double>(), where);
  }
}

TEST_F(CliDatasetsTest, WingRecoversThePaperLikeLiftAndDrag) {
  const json fit = RunOk({"sysid", "wing", "--coeffs", kSysid + "/wing/coeffs.csv",
                          "--geometry", kSysid + "/wing/geometry.csv"});
  for (const char* key : {"C_L0", "C_L1", "C_D0", "C_D1"}) {
    ExpectWithin3Se(fit, key, truth_["wing"][key].get<double>());
  }
  EXPECT_EQ(fit["n"], 29);
}

TEST_F(CliDatasetsTest, MotorRecoversKmAndRm) {
  const json fit = RunOk({"sysid", "motor", "--input", kSysid + "/motor/motor.csv"});
  ExpectWithin3Se(fit, "k_m", truth_["motor"]["k_m"].get<double>());
  ExpectWithin3Se(fit, "R_m", truth_["motor"]["R_m"].get<double>());
  EXPECT_EQ(fit["n"], 15);
}

TEST_F(CliDatasetsTest, TareRecoversThePlatformDrag) {
  const json fit = RunOk({"sysid", "tare", "--input", kSysid + "/tare/tare.csv"});
  ExpectWithin3Se(fit, "k_d", truth_["tare"]["k_d"].get<double>());
  EXPECT_EQ(fit["n"], 11);
}

TEST_F(CliDatasetsTest, PropRecoversTheCoefficientsInAllThreeForms) {
  const json& t = truth_["prop"];
  for (const char* file : {"points.csv", "points_with_omega.csv"}) {
    const json fit = RunOk({"sysid", "prop", "--input", kSysid + "/propeller/" + file, "--motor",
                            kSysid + "/propeller/motor.json", "--radius", "0.02"});
    EXPECT_EQ(fit["n"], 95) << file;
    for (const char* key : {"c1", "c2", "c3", "kappa_p"}) {
      ExpectWithin3Se(fit, key, t[key].get<double>(), file);
    }
  }
  const json fit = RunOk({"sysid", "prop", "--input", kSysid + "/propeller/database.csv",
                          "--radius", "0.02"});
  for (const char* key : {"c1", "c2", "c3", "kappa_p"}) {
    ExpectWithin3Se(fit, key, t[key].get<double>(), "database.csv");
  }
}

}  // namespace
}  // namespace samara::testing
