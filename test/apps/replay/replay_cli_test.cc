// `samara replay` as the operator runs it (a subprocess): the shipped
// recorded campaigns (datasets/campaigns/) replay to the simulator's truth
// within the stated multiples of their standard errors, with the JSON keys
// of docs/cli.md, the CSVs and report.html with drawn figures; the CSVs it writes
// give the same numbers through `samara sysid`; regenerating a campaign
// from its plan and seed gives the same identification; `samara run` writes
// the same report at the end of a complete campaign; a log recorded by
// Debian's lcm-logger replays with no flags; bad input (missing file, not a
// log, a cut log, a log without its rig file, an existing output) gets one
// clear line and a non-zero exit, and never replaces a file.
#include <fcntl.h>
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "lcmtypes/channels.h"
#include "lib/logio/event_log.h"
#include "test/support/png_check.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

std::string Datasets(const std::string& rel) {
  return std::string(SAMARA_DATASETS_DIR) + "/" + rel;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

pid_t Spawn(const std::vector<std::string>& args, const std::string& out) {
  const pid_t pid = fork();
  if (pid == 0) {
    const int o = open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int i = open("/dev/null", O_RDONLY);
    dup2(o, 1);
    dup2(o, 2);
    dup2(i, 0);
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

int Wait(pid_t pid, std::chrono::seconds timeout = std::chrono::seconds(240)) {
  const auto end = Clock::now() + timeout;
  while (Clock::now() < end) {
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid)
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  return -1;
}

class ReplayCli : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/samara_replay_cli_XXXXXX";
    dir_ = mkdtemp(tmpl);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (fs::path(dir_) / name).string(); }
  // Runs samara with `args`; returns the exit code, `text` its stdout+stderr.
  int Samara(const std::vector<std::string>& args, std::string* text = nullptr) {
    std::vector<std::string> full = {SAMARA_CLI_PATH};
    full.insert(full.end(), args.begin(), args.end());
    const std::string out = Path(fmt::format("out_{}.txt", ++calls_));
    const int code = Wait(Spawn(full, out));
    if (text) *text = ReadFile(out);
    return code;
  }
  json Replay(const std::vector<std::string>& inputs, const std::string& out, int want = 0) {
    std::vector<std::string> args = {"replay"};
    args.insert(args.end(), inputs.begin(), inputs.end());
    args.insert(args.end(), {"--out", Path(out), "--json", Path(out + ".json")});
    std::string text;
    EXPECT_EQ(Samara(args, &text), want) << text;
    return json::parse(ReadFile(Path(out + ".json")));
  }
  std::string dir_;
  int calls_ = 0;
};

// |estimate − truth| ≤ k SE, and the SE is a real number.
void ExpectNearTruth(const json& fit, const std::string& key, double k) {
  SCOPED_TRACE(key);
  ASSERT_TRUE(fit.contains(key) && fit.contains(key + "_se")) << fit.dump().substr(0, 400);
  ASSERT_TRUE(fit.contains("truth") && fit["truth"].contains(key));
  const double value = fit[key], se = fit[key + "_se"], truth = fit["truth"][key];
  EXPECT_GT(se, 0.0);
  EXPECT_LE(std::abs(value - truth), k * se) << value << " ± " << se << " vs " << truth;
}

void ExpectLogsLossless(const json& j, size_t n) {
  ASSERT_EQ(j["logs"].size(), n);
  for (const json& l : j["logs"]) {
    EXPECT_EQ(l["lost"], 0) << l["log"];
    EXPECT_GT(l["messages"].get<int>(), 1000) << l["log"];
    EXPECT_GT(l["points"].get<int>(), 2) << l["log"];
    EXPECT_TRUE(l["error"].is_null()) << l["log"];
  }
}

// The shipped wing campaign: one wing at five pitches. Every configuration's
// C_T, C_Q and the lift/drag set within 4 SE of the truth; the C_T, C_Q SEs
// carry the bias knots' error that all points of a run share, beyond the
// fit's own (which alone is 3x too small, see the README).
TEST_F(ReplayCli, ShippedWingCampaignRecoversTheTruth) {
  const json j = Replay({Datasets("campaigns/wing_w3")}, "wing");
  ExpectLogsLossless(j, 5);
  ASSERT_EQ(j["ctcq"].size(), 5u);
  for (const json& c : j["ctcq"]) {
    for (const char* k : {"config", "wing", "beta_deg", "C_T", "C_T_se", "C_Q", "C_Q_se", "n"})
      EXPECT_TRUE(c.contains(k)) << k;
    EXPECT_EQ(c["n"], 3);
    ExpectNearTruth(c, "C_T", 4.0);
    ExpectNearTruth(c, "C_Q", 4.0);
    EXPECT_GT(c["C_T_se"].get<double>(), c["C_T_se_fit"].get<double>());
  }
  ASSERT_TRUE(j.contains("wing"));
  for (const char* k : {"C_L0", "C_L1", "C_D0", "C_D1"}) ExpectNearTruth(j["wing"], k, 4.0);
  for (const char* k : {"rmse_C_T", "rmse_C_Q", "objective", "rho"})
    EXPECT_TRUE(j["wing"].contains(k));
  EXPECT_TRUE(j["wing"]["converged"].get<bool>());
  EXPECT_FALSE(j.contains("motor") || j.contains("prop") || j.contains("tare"));
  EXPECT_EQ(j["report"], "report.html");
  const std::string html = ReadFile(Path("wing/report.html"));
  EXPECT_NE(html.find("C_L1"), std::string::npos);
  EXPECT_NE(html.find("Ljung"), std::string::npos);  // the whiteness verdicts
  for (const char* f : {"points_wing.csv", "coeffs.csv", "geometry.csv", "estimates.csv"})
    EXPECT_TRUE(fs::exists(Path(std::string("wing/") + f))) << f;
  std::string why;
  EXPECT_TRUE(
      samara::testing::PngLooksDrawn(Path("wing/wing_C_T_vs_pitch.png"), 900, 500, 0.01, &why))
      << why;
  EXPECT_TRUE(samara::testing::PngLooksDrawn(Path("wing/acf_wing_C_T.png"), 900, 500, 0.005, &why))
      << why;
  // What the rig did: the first wing run's time series, phases shaded.
  EXPECT_NE(html.find("phases shaded"), std::string::npos);
  for (const char* panel : {"speed", "force", "torque"}) {
    EXPECT_TRUE(samara::testing::PngLooksDrawn(
        Path(std::string("wing/series_wing_") + panel + ".png"), 900, 380, 0.02, &why))
        << panel << ": " << why;
  }
}

// The shipped tare + propeller campaign replayed with the motor sweep: k_d,
// k_m, R_m and all four propeller coefficients within 4 SE, the propeller
// reduced with the k_d of its own campaign's tare and fitted through the
// motor fit of the same replay.
TEST_F(ReplayCli, ShippedPropellerAndMotorCampaignsRecoverTheTruth) {
  const json j =
      Replay({Datasets("campaigns/tare_prop"), Datasets("campaigns/motor_sweep")}, "prop");
  ExpectLogsLossless(j, 7);
  ExpectNearTruth(j["tare"], "k_d", 4.0);
  ExpectNearTruth(j["motor"], "k_m", 4.0);
  ExpectNearTruth(j["motor"], "R_m", 4.0);
  for (const char* k : {"c1", "c2", "c3", "kappa_p"}) ExpectNearTruth(j["prop"], k, 4.0);
  EXPECT_EQ(j["prop"]["motor_source"], "the motor fit of this replay");
  // The motor constants are estimates: their uncertainty widens c3's SE
  // beyond the one conditional on them.
  EXPECT_TRUE(j["prop"]["motor_uncertainty_included"].get<bool>());
  EXPECT_GT(j["prop"]["c3_se"].get<double>(),
            2.0 * j["prop"]["se_given_motor"]["c3"].get<double>());
  EXPECT_NE(j["prop"]["k_d_source"].get<std::string>().find("tare of the same campaign"),
            std::string::npos);
  EXPECT_DOUBLE_EQ(j["prop"]["k_d"].get<double>(), j["tare"]["k_d"].get<double>());
  for (const char* k : {"rmse_thrust", "n", "radius", "rho", "k_m", "R_m"})
    EXPECT_TRUE(j["prop"].contains(k)) << k;
  std::string why;
  EXPECT_TRUE(samara::testing::PngLooksDrawn(Path("prop/prop_thrust_vs_free_stream.png"), 900, 500,
                                             0.01, &why))
      << why;
  EXPECT_TRUE(samara::testing::PngLooksDrawn(Path("prop/motor_omega_measured_vs_predicted.png"),
                                             800, 500, 0.01, &why))
      << why;
  // Alone, the propeller campaign has no motor fit: c1, c2 from ω.
  const json alone = Replay({Datasets("campaigns/tare_prop")}, "alone");
  ExpectNearTruth(alone["prop"], "c1", 4.0);
  ExpectNearTruth(alone["prop"], "c2", 4.0);
  EXPECT_FALSE(alone.contains("motor"));
}

// The CSVs replay writes are the sysid commands' inputs: the same numbers.
TEST_F(ReplayCli, WrittenCsvsGiveTheSameNumbersThroughSysid) {
  const json j = Replay({Datasets("campaigns/wing_w3"), Datasets("campaigns/tare_prop"),
                         Datasets("campaigns/motor_sweep")},
                        "all");
  std::string text;
  ASSERT_EQ(Samara({"sysid", "ctcq", "--points", Path("all/points_wing.csv"), "--json",
                    Path("ctcq.json")},
                   &text),
            0)
      << text;
  const json ctcq = json::parse(ReadFile(Path("ctcq.json")));
  ASSERT_EQ(ctcq["configs"].size(), j["ctcq"].size());
  for (size_t i = 0; i < j["ctcq"].size(); ++i) {
    EXPECT_EQ(ctcq["configs"][i]["config"], j["ctcq"][i]["config"]);
    EXPECT_NEAR(ctcq["configs"][i]["C_T"].get<double>(), j["ctcq"][i]["C_T"].get<double>(),
                1e-12 * std::abs(j["ctcq"][i]["C_T"].get<double>()));
    EXPECT_NEAR(ctcq["configs"][i]["C_Q_se"].get<double>(),
                j["ctcq"][i]["C_Q_se_fit"].get<double>(),
                1e-9 * j["ctcq"][i]["C_Q_se_fit"].get<double>());
  }
  ASSERT_EQ(
      Samara({"sysid", "tare", "--input", Path("all/points_tare.csv"), "--json", Path("tare.json")},
             &text),
      0)
      << text;
  EXPECT_NEAR(json::parse(ReadFile(Path("tare.json")))["k_d"].get<double>(),
              j["tare"]["k_d"].get<double>(), 1e-12 * j["tare"]["k_d"].get<double>());
  ASSERT_EQ(Samara({"sysid", "motor", "--input", Path("all/points_motor.csv"), "--json",
                    Path("motor.json")},
                   &text),
            0)
      << text;
  const json motor = json::parse(ReadFile(Path("motor.json")));
  EXPECT_NEAR(motor["k_m"].get<double>(), j["motor"]["k_m"].get<double>(), 1e-12);
  // The same writer: every key sysid motor writes, replay writes too.
  for (const auto& [key, value] : motor.items()) {
    if (key == "command" || key == "input") continue;
    EXPECT_TRUE(j["motor"].contains(key)) << key;
  }
  ASSERT_EQ(Samara({"sysid", "wing", "--coeffs", Path("all/coeffs.csv"), "--geometry",
                    Path("all/geometry.csv"), "--json", Path("lift.json")},
                   &text),
            0)
      << text;
  EXPECT_NEAR(json::parse(ReadFile(Path("lift.json")))["C_L1"].get<double>(),
              j["wing"]["C_L1"].get<double>(), 1e-6);
}

// Same plan, same seed: the same identification (the shipped campaign is
// what datasets/campaigns/make.sh makes today).
TEST_F(ReplayCli, RegeneratingAShippedCampaignIsDeterministic) {
  for (const std::string name : {"motor_sweep", "wing_w3"}) {
    SCOPED_TRACE(name);
    std::string text;
    ASSERT_EQ(Samara({"run", Datasets("campaigns/" + name + "/plan.toml"), "--rig",
                      Datasets("campaigns/" + name + "/rig.toml"), "--out", Path("regen_" + name),
                      "--time-scale", "0", "--yes", "--no-report"},
                     &text),
              0)
        << text;
    EXPECT_FALSE(fs::exists(Path("regen_" + name + "/report.html")));
    const json again = Replay({Path("regen_" + name)}, "again_" + name);
    const json shipped = Replay({Datasets("campaigns/" + name)}, "shipped_" + name);
    const char* fit = name == "motor_sweep" ? "motor" : "wing";
    for (const char* k : {"k_m", "R_m", "C_L0", "C_L1", "C_D0", "C_D1"}) {
      if (!shipped[fit].contains(k)) continue;
      EXPECT_EQ(again[fit][k].get<double>(), shipped[fit][k].get<double>()) << k;
      EXPECT_EQ(again[fit][std::string(k) + "_se"].get<double>(),
                shipped[fit][std::string(k) + "_se"].get<double>())
          << k;
    }
    ASSERT_EQ(again["logs"].size(), shipped["logs"].size());
    for (size_t i = 0; i < again["logs"].size(); ++i)
      EXPECT_EQ(again["logs"][i]["messages"], shipped["logs"][i]["messages"]);
  }
}

// `samara run` replays a complete campaign into its own folder: report.html
// and the same CSVs as `samara replay DIR`.
TEST_F(ReplayCli, RunWritesTheReplayReportAtTheEnd) {
  std::string text;
  ASSERT_EQ(Samara({"run", Datasets("campaigns/motor_sweep/plan.toml"), "--rig",
                    Datasets("campaigns/motor_sweep/rig.toml"), "--out", Path("run"),
                    "--time-scale", "0", "--yes"},
                   &text),
            0)
      << text;
  EXPECT_NE(text.find("report: " + Path("run") + "/report.html"), std::string::npos) << text;
  const std::string html = ReadFile(Path("run/report.html"));
  EXPECT_NE(html.find("k_m"), std::string::npos);
  EXPECT_TRUE(fs::exists(Path("run/points_motor.csv")));
  const json j = Replay({Path("run")}, "rep");
  EXPECT_EQ(ReadFile(Path("run/points_motor.csv")), ReadFile(Path("rep/points_motor.csv")));
  EXPECT_EQ(ReadFile(Path("run/estimates.csv")), ReadFile(Path("rep/estimates.csv")));
}

// A fit that does not identify: exit 3 naming the fit and why, after
// everything else is written (the JSON says converged: false). One voltage
// on one load cannot separate k_m from R_m.
TEST_F(ReplayCli, AFitThatDoesNotIdentifyExits3AfterWritingEverything) {
  std::ofstream(Path("plan.toml")) << R"([campaign]
name = "one_voltage"
[[configs]]
kind = "motor"
loads = ["p100"]
repeats = 3
rest_s = 1.0
end_rest_s = 1.0
settle_s = 2.0
measure_s = 4.0
voltages_V = [1.5]
[sim.loads.p100]
c1 = 6.23e-8
c2 = 0.535
c3 = 2.32e-10
kappa_p = 1.2
r_p = 0.02
)";
  std::string text;
  ASSERT_EQ(Samara({"run", Path("plan.toml"), "--rig", Datasets("campaigns/motor_sweep/rig.toml"),
                    "--out", Path("run"), "--time-scale", "0", "--yes", "--no-report"},
                   &text),
            0)
      << text;
  EXPECT_EQ(
      Samara({"replay", Path("run"), "--out", Path("rep"), "--json", Path("rep.json")}, &text), 3);
  EXPECT_NE(text.find("not identified (results written): motor: "), std::string::npos) << text;
  const json j = json::parse(ReadFile(Path("rep.json")));
  EXPECT_FALSE(j["motor"]["converged"].get<bool>());
  EXPECT_FALSE(j["motor"]["reason"].get<std::string>().empty());
  ASSERT_EQ(j["not_identified"].size(), 1u);
  EXPECT_EQ(j["not_identified"][0]["fit"], "motor");
  EXPECT_TRUE(fs::exists(Path("rep/report.html")));
  EXPECT_NE(ReadFile(Path("rep/report.html")).find("NOT IDENTIFIED: motor"), std::string::npos);
  EXPECT_TRUE(fs::exists(Path("rep/points_motor.csv")));
}

// Outputs are never replaced without --force; with it they are.
TEST_F(ReplayCli, AnExistingOutputIsRefusedWithoutForce) {
  Replay({Datasets("campaigns/motor_sweep")}, "out");
  const std::string before = ReadFile(Path("out/report.html"));
  std::ofstream(Path("out/report.html")) << "operator's notes";
  std::string text;
  EXPECT_EQ(Samara({"replay", Datasets("campaigns/motor_sweep"), "--out", Path("out")}, &text), 1);
  EXPECT_NE(text.find("exists; pass --force"), std::string::npos) << text;
  EXPECT_EQ(ReadFile(Path("out/report.html")), "operator's notes");
  EXPECT_EQ(
      Samara({"replay", Datasets("campaigns/motor_sweep"), "--out", Path("out"), "--force"}, &text),
      0)
      << text;
  EXPECT_EQ(ReadFile(Path("out/report.html")), before);
}

// A copy of a shipped log without its SAMARA_SESSION events (what a foreign
// recorder that missed the announcements would hold), or cut mid-event.
std::string RewriteLog(const std::string& from_xz, const std::string& to, bool drop_sessions,
                       double keep_fraction, const std::string& tmp) {
  const std::string raw = tmp + "/raw.lcm";
  EXPECT_EQ(std::system(fmt::format(XZ_PATH " -dc '{}' > '{}'", from_xz, raw).c_str()), 0);
  auto reader = samara::logio::EventLogReader::Open(raw);
  EXPECT_TRUE(reader.ok());
  auto writer = samara::logio::EventLogWriter::Create(to, true);
  EXPECT_TRUE(writer.ok());
  samara::logio::LogEvent e;
  while (*(*reader)->Next(&e)) {
    if (drop_sessions && e.channel == samara::channels::kSession) continue;
    (void)(*writer)->Write(e.channel, e.timestamp_us, e.data.data(), e.data.size());
  }
  writer->reset();
  if (keep_fraction < 1.0)
    fs::resize_file(to, static_cast<uintmax_t>(fs::file_size(to) * keep_fraction) + 7);
  return to;
}

TEST_F(ReplayCli, BadInputGetsOneLineAndANonZeroExit) {
  std::string text;
  // Missing file.
  EXPECT_EQ(Samara({"replay", Path("nope.lcm"), "--out", Path("o1")}, &text), 1);
  EXPECT_NE(text.find("nope.lcm"), std::string::npos) << text;
  // Not a log.
  std::ofstream(Path("notes.txt")) << "config,omega\nw3,6.28\n";
  EXPECT_EQ(Samara({"replay", Path("notes.txt"), "--out", Path("o2")}, &text), 1);
  EXPECT_NE(text.find("not an LCM event log"), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(Path("o2/report.html")));
  // A folder that is no campaign.
  fs::create_directories(Path("empty"));
  EXPECT_EQ(Samara({"replay", Path("empty"), "--out", Path("o3")}, &text), 1);
  EXPECT_NE(text.find("campaign.json"), std::string::npos) << text;
  // A wing log without its rig file (no load-cell geometry): nothing usable.
  const std::string bare = RewriteLog(Datasets("campaigns/wing_w3/002_w3_b20.lcm.xz"),
                                      Path("bare.lcm"), true, 1.0, dir_);
  EXPECT_EQ(Samara({"replay", bare, "--out", Path("o4")}, &text), 1);
  EXPECT_NE(text.find("no rig file"), std::string::npos) << text;
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1) << text;
  // Two sessions interleaved in one log (two rigs on one URL): refused.
  {
    std::vector<samara::logio::LogEvent> events;
    for (const std::string& xz : {Datasets("campaigns/wing_w3/001_w3_b10.lcm.xz"),
                                  Datasets("campaigns/motor_sweep/001_motor_p080.lcm.xz")}) {
      const std::string raw = Path("part.lcm");
      ASSERT_EQ(std::system(fmt::format(XZ_PATH " -dc '{}' > '{}'", xz, raw).c_str()), 0);
      auto reader = samara::logio::EventLogReader::Open(raw);
      ASSERT_TRUE(reader.ok());
      samara::logio::LogEvent e;
      while (*(*reader)->Next(&e)) events.push_back(e);
    }
    std::stable_sort(events.begin(), events.end(),
                     [](const auto& a, const auto& b) { return a.timestamp_us < b.timestamp_us; });
    auto writer = samara::logio::EventLogWriter::Create(Path("two.lcm"), true);
    ASSERT_TRUE(writer.ok());
    for (const auto& e : events)
      (void)(*writer)->Write(e.channel, e.timestamp_us, e.data.data(), e.data.size());
    writer->reset();
    EXPECT_EQ(Samara({"replay", Path("two.lcm"), "--out", Path("o7")}, &text), 1);
    EXPECT_NE(text.find("session"), std::string::npos) << text;
    EXPECT_FALSE(fs::exists(Path("o7/report.html")));
  }
  // A log cut mid-event: what is there is reduced and written, and the
  // exit says the input was damaged.
  const std::string cut = RewriteLog(Datasets("campaigns/wing_w3/002_w3_b20.lcm.xz"),
                                     Path("cut.lcm"), false, 0.8, dir_);
  const json j = Replay({cut}, "o5", 1);
  EXPECT_EQ(j["ctcq"].size(), 1u);
  EXPECT_GE(j["ctcq"][0]["n"].get<int>(), 2);
  EXPECT_TRUE(fs::exists(Path("o5/report.html")));
  EXPECT_EQ(Samara({"replay", cut, "--out", Path("o6")}, &text), 1);
  EXPECT_NE(text.find("cut short mid-event"), std::string::npos) << text;
}

// A campaign folder that lost one of its logs: one line naming it, the
// results of the rest written, exit 1.
TEST_F(ReplayCli, ACampaignWithAMissingLogGivesTheRestAndExits1) {
  fs::copy(Datasets("campaigns/wing_w3"), Path("wing"), fs::copy_options::recursive);
  fs::remove(Path("wing/003_w3_b30.lcm.xz"));
  const json j = Replay({Path("wing")}, "rest", 1);
  ASSERT_EQ(j["ctcq"].size(), 4u);
  EXPECT_TRUE(j.contains("wing"));  // four pitches still fit Eq. 21
  ASSERT_EQ(j["logs"].size(), 5u);
  EXPECT_FALSE(j["logs"][2]["error"].is_null());
  EXPECT_TRUE(fs::exists(Path("rest/report.html")));
  std::string text;
  EXPECT_EQ(Samara({"replay", Path("wing"), "--out", Path("rest2")}, &text), 1);
  EXPECT_NE(text.find("003_w3_b30.lcm"), std::string::npos) << text;
  EXPECT_NE(text.find("results written for what was usable"), std::string::npos) << text;
}

// Debian's lcm-logger (found at configure time) records `samara run --url`;
// its log replays with no flags: rig and plan come from the log.
TEST_F(ReplayCli, LcmLoggerLogReplaysWithNoFlags) {
  if (std::string(LCM_LOGGER_PATH).empty())
    GTEST_SKIP() << "lcm-logger not found at configure time";
  const std::string url = "udpm://239.255.76.67:7731?ttl=0";
  std::ofstream(Path("plan.toml"))
      << "[campaign]\nname = \"logger\"\ngeometry = \"" << Datasets("sysid/wing/geometry.csv")
      << "\"\n[[configs]]\nkind = \"wing\"\nwing = \"w3\"\n"
         "beta_deg = [20]\nrest_s = 1.0\nsettle_s = 3.0\n"
         "measure_s = 2.0\nrates_rad_per_s = [15.708, 31.416, 43.98]\n";
  // A 4 MB receive buffer (capped at net.core.rmem_max): with the default
  // 208 KB, a logger starved for a second on a loaded machine drops datagrams.
  const pid_t logger =
      Spawn({LCM_LOGGER_PATH, "-q", "--lcm-url=" + url + "&recv_buf_size=4194304", Path("logger.lcm")}, Path("logger.txt"));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  std::string text;
  const int code =
      Samara({"run", Path("plan.toml"), "--rig", Datasets("rigs/sim_wing.toml"), "--out",
              Path("run"), "--time-scale", "2", "--yes", "--url", url, "--no-report"},
             &text);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  kill(logger, SIGINT);
  Wait(logger);
  ASSERT_EQ(code, 0) << text;
  const json j = Replay({Path("logger.lcm")}, "lcm");
  ASSERT_EQ(j["ctcq"].size(), 1u);
  EXPECT_EQ(j["ctcq"][0]["config"], "w3_b20");
  EXPECT_EQ(j["ctcq"][0]["n"], 3);
  EXPECT_NEAR(j["ctcq"][0]["C_T"].get<double>(), j["ctcq"][0]["truth"]["C_T"].get<double>(),
              0.02 * j["ctcq"][0]["truth"]["C_T"].get<double>());
}

}  // namespace
