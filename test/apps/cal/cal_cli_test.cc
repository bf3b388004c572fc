// End-to-end tests of `samara cal` on the constructed calibration files
// (datasets/cal/, test/drivers/ati/daq/fixtures/) against ATIDAQ's
// construction computed by an independent script.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;

struct CliRun {
  int exit_code = -1;
  std::string out, err;
};

std::string Slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class CalCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / fmt::format("samara_cal_cli_{}_{}", ::getpid(),
                                                   ::testing::UnitTest::GetInstance()->random_seed());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Arguments are single-quoted for the shell; none of ours holds a quote.
  CliRun Samara(const std::string& args) {
    const fs::path out = dir_ / "stdout", err = dir_ / "stderr";
    const std::string cmd = fmt::format("'{}' {} >'{}' 2>'{}'", SAMARA_CLI_PATH, args,
                                        out.string(), err.string());
    const int status = std::system(cmd.c_str());
    CliRun r;
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = Slurp(out);
    r.err = Slurp(err);
    return r;
  }
  std::string Write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
    return (dir_ / name).string();
  }

  fs::path dir_;
  const std::string cal_ = std::string(SAMARA_DATASETS_DIR) + "/cal/FT99999.cal";
};

// ATIDAQ's matrices and wrenches as test/drivers/ati/daq/atidaq_reference.py
// computes them, independently of the C++ (atidaq_reference_is_current
// checks the JSON is that script's output).
nlohmann::json Reference() {
  return nlohmann::json::parse(
      Slurp(fs::path(SAMARA_DATASETS_DIR) / ".." / "test/drivers/ati/daq/atidaq_reference.json"));
}

double LargestAbs(const nlohmann::json& values) {
  double m = 0;
  for (const auto& v : values)
    m = std::max(m, v.is_array() ? LargestAbs(v) : std::abs(v.get<double>()));
  return m;
}

TEST_F(CalCliTest, EveryFileGivesAtidaqsMatrixInSiWithAndWithoutVolts) {
  const nlohmann::json ref = Reference();
  const auto& volts = ref["volts"];
  const std::string volts_arg = fmt::format(
      "{},{},{},{},{},{}", volts[0].get<double>(), volts[1].get<double>(), volts[2].get<double>(),
      volts[3].get<double>(), volts[4].get<double>(), volts[5].get<double>());
  ASSERT_GE(ref["files"].size(), 4u);
  for (const auto& [file, expected] : ref["files"].items()) {
    const std::string path = (fs::path(SAMARA_DATASETS_DIR) / ".." / file).string();
    for (bool with_volts : {false, true}) {
      const std::string json_path = (dir_ / "cal.json").string();
      CliRun r = Samara(fmt::format("cal '{}' {} --json '{}'", path,
                                    with_volts ? "--volts " + volts_arg : "", json_path));
      ASSERT_EQ(r.exit_code, 0) << file << ": " << r.err;
      auto j = nlohmann::json::parse(Slurp(json_path));
      fs::remove(json_path);
      const double scale = LargestAbs(expected["matrix"]);
      double worst = 0;
      for (int row = 0; row < 6; ++row) {
        for (int col = 0; col < 6; ++col) {
          worst = std::max(worst, std::abs(j["matrix"][row][col].get<double>() -
                                           expected["matrix"][row][col].get<double>()));
        }
      }
      EXPECT_LE(worst / scale, 1e-9) << file << ": matrix off by " << worst / scale;
      if (!with_volts) {
        EXPECT_FALSE(j.contains("wrench"));
        continue;
      }
      const double wscale = LargestAbs(expected["wrench"]);
      double wworst = 0;
      for (int k = 0; k < 6; ++k) {
        wworst = std::max(
            wworst, std::abs(j["wrench"][k].get<double>() - expected["wrench"][k].get<double>()));
      }
      EXPECT_LE(wworst / wscale, 1e-9) << file << ": wrench off by " << wworst / wscale;
      std::printf(
          "%s: matrix agrees with ATIDAQ to %.2e, wrench to %.2e (relative to the largest "
          "element)\n",
          file.c_str(), worst / scale, wworst / wscale);
    }
  }
}

TEST_F(CalCliTest, Version10FilesAreReadAndSaySo) {
  const std::string json_path = (dir_ / "v10.json").string();
  CliRun r =
      Samara(fmt::format("cal '{}/cal/FT10001.cal' --json '{}'", SAMARA_DATASETS_DIR, json_path));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("CalFileVersion 1.0"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("ATIDAQ's construction"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("temperature compensation: in the file"), std::string::npos) << r.out;
  auto j = nlohmann::json::parse(Slurp(json_path));
  EXPECT_EQ(j["cal_file_version"], "1.0");
  EXPECT_EQ(j["matrix_source"], "Axis");
  EXPECT_FALSE(j.contains("user_axis_check"));
  EXPECT_TRUE(j["temperature_compensation"]["available"].get<bool>());
  EXPECT_EQ(j["channels"], 7);
  // Nano17 SI-12-0.12: 17 N on Fz, 120 N·mm = 0.12 N·m on the torques.
  EXPECT_DOUBLE_EQ(j["max"][2].get<double>(), 17.0);
  EXPECT_DOUBLE_EQ(j["max"][3].get<double>(), 0.12);
}

TEST_F(CalCliTest, UserAxisRowsAreCheckedAgainstTheConstruction) {
  const std::string json_path = (dir_ / "ua.json").string();
  CliRun good = Samara(fmt::format("cal '{}' --json '{}'", cal_, json_path));
  ASSERT_EQ(good.exit_code, 0) << good.err;
  EXPECT_NE(good.out.find("UserAxis rows agree"), std::string::npos) << good.out;
  EXPECT_TRUE(good.err.empty()) << good.err;
  auto j = nlohmann::json::parse(Slurp(json_path));
  EXPECT_EQ(j["cal_file_version"], "1.1");
  EXPECT_TRUE(j["user_axis_check"]["agrees"].get<bool>());
  EXPECT_LE(j["user_axis_check"]["worst_ratio"].get<double>(), 1.0);

  // One UserAxis number 0.001 off: reported, and the construction is used.
  const std::string mismatch =
      (fs::path(SAMARA_DATASETS_DIR) / ".." / "test/drivers/ati/daq/fixtures/FT99998-mismatch.cal")
          .string();
  const std::string mismatch_json = (dir_ / "mismatch.json").string();
  CliRun bad = Samara(fmt::format("cal '{}' --json '{}'", mismatch, mismatch_json));
  ASSERT_EQ(bad.exit_code, 0) << bad.err;
  EXPECT_NE(bad.err.find("warning"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("row Tx, gauge 2"), std::string::npos) << bad.err;
  auto m = nlohmann::json::parse(Slurp(mismatch_json));
  EXPECT_FALSE(m["user_axis_check"]["agrees"].get<bool>());
  EXPECT_NEAR(m["user_axis_check"]["max_abs_diff"].get<double>(), 0.001, 2e-5);
  EXPECT_EQ(m["matrix"], j["matrix"]);

  // A file with UserAxis rows only: they are the matrix.
  const std::string user_only = Write("user_only.cal",
                                      "<FTSensor Serial=\"U1\"><Calibration ForceUnits=\"N\" "
                                      "TorqueUnits=\"N-mm\" DistUnits=\"mm\">\n"
                                      "<UserAxis Name=\"Fx\" values=\"2 0 0 0 0 0\"/><UserAxis "
                                      "Name=\"Fy\" values=\"0 2 0 0 0 0\"/>\n"
                                      "<UserAxis Name=\"Fz\" values=\"0 0 2 0 0 0\"/><UserAxis "
                                      "Name=\"Tx\" values=\"0 0 0 3 0 0\"/>\n"
                                      "<UserAxis Name=\"Ty\" values=\"0 0 0 0 3 0\"/><UserAxis "
                                      "Name=\"Tz\" values=\"0 0 0 0 0 3\"/>\n"
                                      "</Calibration></FTSensor>\n");
  const std::string user_json = (dir_ / "user_only.json").string();
  CliRun u = Samara(fmt::format("cal '{}' --json '{}'", user_only, user_json));
  ASSERT_EQ(u.exit_code, 0) << u.err;
  auto uj = nlohmann::json::parse(Slurp(user_json));
  EXPECT_EQ(uj["matrix_source"], "UserAxis");
  EXPECT_DOUBLE_EQ(uj["matrix"][3][3].get<double>(), 0.003);
}

TEST_F(CalCliTest, BadInputFailsWithOneClearMessage) {
  CliRun r = Samara(fmt::format("cal '{}' --volts 1,2,3", cal_));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("samara: --volts: 3 values, expected six"), std::string::npos) << r.err;
  r = Samara(fmt::format("cal '{}' --volts 1,2,3,4,5,nan", cal_));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("not a finite number"), std::string::npos) << r.err;

  const std::string broken =
      Write("broken.cal",
            "<?xml version=\"1.0\"?>\n<FTSensor Serial=\"X\">\n"
            "  <Calibration ForceUnits=\"N\" TorqueUnits=\"N-m\" DistUnits=\"m\">\n"
            "    <Axis Name=\"Fx\" values=\"1 2 3\"/>\n"
            "  </Calibration>\n</FTSensor>\n");
  r = Samara(fmt::format("cal '{}'", broken));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("broken.cal:4:5"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;

  r = Samara(fmt::format("cal '{}'", (dir_ / "missing.cal").string()));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("missing.cal"), std::string::npos) << r.err;
}

// A gauge value written "+-0.04925" was read as -0.04925 without a word.
// Every command that reads the file refuses it, naming file:line, exit 1
// (doctor: a FAIL naming it).
TEST_F(CalCliTest, AGaugeValueThatIsNotANumberIsRefusedByEveryCommand) {
  std::string text = Slurp(cal_);
  const std::string good = "values=\"  0.04925  -0.02873";
  ASSERT_NE(text.find(good), std::string::npos);
  text.replace(text.find(good), good.size(), "values=\"  +-0.04925  -0.02873");
  const std::string bad = Write("FT99999-plusminus.cal", text);
  const std::string where = "FT99999-plusminus.cal:11:";
  CliRun r = Samara(fmt::format("cal '{}'", bad));
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find(where), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("'+-0.04925' is not a finite number"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;

  const std::string rig = Write("rig.toml", fmt::format(R"([rig]
name = "plusminus"

[limits]
max_turntable_rate_rad_per_s = 10.0
max_turntable_accel_rad_per_s2 = 5.0
max_supply_voltage_V = 3.0
max_supply_current_A = 3.0
command_timeout_s = 0.5

[devices.load_cell]
kind = "force_torque"
uri = "atidaq+sim://"
cal_file = "{}"
)",
                                                        bad));
  r = Samara(fmt::format("drive '{}' --url memq:// --duration 1", rig));
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.err.find(where), std::string::npos) << r.err;
  const std::string json = (dir_ / "doctor.json").string();
  r = Samara(fmt::format("doctor '{}' --url memq:// --json '{}'", rig, json));
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  const auto j = nlohmann::json::parse(Slurp(json));
  bool named = false;
  for (const auto& c : j["checks"]) {
    if (c["device"] == "load_cell" && c["check"] == "calibration") {
      EXPECT_EQ(c["status"], "FAIL") << c.dump();
      named = c["message"].get<std::string>().find(where) != std::string::npos;
    }
  }
  EXPECT_TRUE(named) << j.dump();
}

}  // namespace
