// End-to-end tests of `samara cal` on the fictitious example calibration.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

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

TEST_F(CalCliTest, PrintsSerialUnitsAndSiMatrixAndWritesJson) {
  const std::string json_path = (dir_ / "cal.json").string();
  CliRun r = Samara(fmt::format("cal '{}' --json '{}'", cal_, json_path));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("FT99999"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("lbf-in"), std::string::npos) << r.out;
  auto j = nlohmann::json::parse(Slurp(json_path));
  EXPECT_EQ(j["serial"], "FT99999");
  ASSERT_EQ(j["matrix"].size(), 6u);
  ASSERT_EQ(j["matrix"][0].size(), 6u);
  // Row Fx, column 3: -6.41930 lbf/V in the file.
  EXPECT_DOUBLE_EQ(j["matrix"][0][3].get<double>(), -6.41930 * 4.44822);
  // Row Tz, column 1: -6.73210 lbf·in/V.
  EXPECT_DOUBLE_EQ(j["matrix"][5][1].get<double>(), -6.73210 * 0.112985);
  EXPECT_FALSE(j.contains("wrench"));
}

TEST_F(CalCliTest, VoltsGiveTheWrench) {
  const std::string json_path = (dir_ / "w.json").string();
  CliRun r = Samara(fmt::format("cal '{}' --volts 0.1,0,0,0,0,-0.2 --json '{}'", cal_, json_path));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("wrench"), std::string::npos);
  auto j = nlohmann::json::parse(Slurp(json_path));
  ASSERT_EQ(j["wrench"].size(), 6u);
  // Fz = 0.1·3.41107 − 0.2·(−0.02218) lbf.
  EXPECT_NEAR(j["wrench"][2].get<double>(), (0.1 * 3.41107 - 0.2 * -0.02218) * 4.44822, 1e-12);
  EXPECT_NEAR(j["wrench"][5].get<double>(), (0.1 * 0.12733 - 0.2 * -6.71893) * 0.112985, 1e-12);
}

TEST_F(CalCliTest, BadInputFailsWithOneClearMessage) {
  CliRun r = Samara(fmt::format("cal '{}' --volts 1,2,3", cal_));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("samara: --volts: 3 values, expected six"), std::string::npos) << r.err;
  r = Samara(fmt::format("cal '{}' --volts 1,2,3,4,5,nan", cal_));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("not a finite number"), std::string::npos) << r.err;

  const std::string broken = Write("broken.cal",
                                   "<?xml version=\"1.0\"?>\n<FTSensor Serial=\"X\">\n"
                                   "  <Calibration ForceUnits=\"N\" TorqueUnits=\"N-m\" DistUnits=\"m\">\n"
                                   "    <UserAxis Name=\"Fx\" values=\"1 2 3\"/>\n"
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

}  // namespace
