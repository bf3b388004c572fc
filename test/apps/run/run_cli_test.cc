// `samara run` as the operator runs it (a subprocess): a campaign to
// "complete" with campaign.json as docs/cli.md pins it; prompts refused without a
// terminal and --yes, answered on a terminal with a live progress line;
// every stop signal mid-campaign ends "aborted" with 128 + the signal, safe
// and with readable logs; a device fault ends 4 and --resume completes;
// folder guards; plan errors with file:line:column; bit-identical logs from
// two invocations; and `--url` recorded by Debian's lcm-logger gives a log
// that carries the session with the rig and the resolved plan;
// --dashboard serves the campaign's live page in-process (every recorded
// message counted, none lost; a busy port refused before anything moves;
// a stop signal with a browser attached still ends safe).
#include <arpa/inet.h>
#include <fcntl.h>
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <httplib.h>
#include <netinet/in.h>
#include <pty.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "lcmtypes/channels.h"
#include "lib/campaign/plan.h"
#include "lib/logio/event_log.h"
#include "samara/run_marker_t.hpp"
#include "samara/session_info_t.hpp"
#include "samara/supply_state_t.hpp"
#include "samara/turntable_state_t.hpp"

namespace {

namespace fs = std::filesystem;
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

class RunCli : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/samara_run_cli_XXXXXX";
    dir_ = mkdtemp(tmpl);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (fs::path(dir_) / name).string(); }
  std::string Write(const std::string& name, const std::string& text) const {
    std::ofstream(Path(name)) << text;
    return Path(name);
  }
  std::string dir_;
};

struct Ending {
  bool exited = false;
  int code = -1;
  bool timed_out = false;
};

// Starts the CLI with stdout/stderr to `out` and stdin from `in` (default
// /dev/null: no terminal); default signal dispositions.
pid_t Spawn(const std::vector<std::string>& args, const std::string& out,
            const std::string& in = "/dev/null") {
  const pid_t pid = fork();
  if (pid == 0) {
    const int o = open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int i = open(in.c_str(), O_RDONLY);
    dup2(o, 1);
    dup2(o, 2);
    dup2(i, 0);
    for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGPIPE}) signal(sig, SIG_DFL);
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

Ending WaitEnd(pid_t pid, std::chrono::seconds timeout = std::chrono::seconds(60)) {
  const auto end = Clock::now() + timeout;
  Ending e;
  while (Clock::now() < end) {
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) {
      e.exited = WIFEXITED(status);
      e.code = e.exited ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      return e;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  e.timed_out = true;
  return e;
}

std::pair<int, std::string> RunSamara(const std::vector<std::string>& args,
                                      const std::string& out) {
  std::vector<std::string> full = {SAMARA_CLI_PATH};
  full.insert(full.end(), args.begin(), args.end());
  const Ending e = WaitEnd(Spawn(full, out));
  EXPECT_FALSE(e.timed_out);
  EXPECT_TRUE(e.exited);
  return {e.code, ReadFile(out)};
}

// Two short tare runs and a driven one on the shipped propeller rig (10, 16
// and 20 s of rig time).
const char kPlan[] = R"([campaign]
name = "cli_tare"
[settle]
mode = "fixed"    # the fault and signal cases count on the runs' lengths
[defaults]
kind = "tare"
rest_s = 1.0
settle_s = 3.0
measure_s = 2.0
[[configs]]
config = "slow"
rates_rad_per_s = [10.0]
[[configs]]
config = "fast"
rates_rad_per_s = [10.0, 20.0]
[[configs]]
kind = "prop"
config = "driven"
rate_rad_per_s = 10.0
voltages_V = [1.0, 1.5, 2.0]
)";

struct LogView {
  samara::logio::ReadStats read;
  uint64_t events = 0;
  std::map<std::string, uint64_t> count;
  std::vector<samara::session_info_t> sessions;
  std::vector<samara::run_marker_t> markers;
  std::vector<samara::turntable_state_t> turntable;
  std::vector<samara::supply_state_t> supply;
};

LogView ReadLog(const std::string& path) {
  LogView v;
  auto r = samara::logio::EventLogReader::Open(path);
  EXPECT_TRUE(r.ok()) << path;
  if (!r.ok()) return v;
  samara::logio::LogEvent e;
  while (true) {
    auto more = (*r)->Next(&e);
    if (!more.ok() || !*more) break;
    ++v.events;
    ++v.count[e.channel];
    const int n = static_cast<int>(e.data.size());
    if (e.channel == samara::channels::kSession) {
      samara::session_info_t m;
      if (m.decode(e.data.data(), 0, n) >= 0) v.sessions.push_back(m);
    } else if (e.channel == samara::channels::kRunMarker) {
      samara::run_marker_t m;
      if (m.decode(e.data.data(), 0, n) >= 0) v.markers.push_back(m);
    } else if (e.channel == samara::channels::kTurntableState) {
      samara::turntable_state_t m;
      if (m.decode(e.data.data(), 0, n) >= 0) v.turntable.push_back(m);
    } else if (e.channel == samara::channels::kSupplyState) {
      samara::supply_state_t m;
      if (m.decode(e.data.data(), 0, n) >= 0) v.supply.push_back(m);
    }
  }
  v.read = (*r)->stats();
  return v;
}

void ExpectSafeEnd(const LogView& v) {
  EXPECT_EQ(v.read.corrupt_events, 0u);
  EXPECT_FALSE(v.read.truncated_tail);
  ASSERT_FALSE(v.turntable.empty());
  EXPECT_EQ(v.turntable.back().commanded_rate_rad_per_s, 0.0);
  EXPECT_LT(std::abs(v.turntable.back().rate_rad_per_s), 0.1);
  ASSERT_GE(v.supply.size(), 2u);
  EXPECT_FALSE(v.supply.back().output_on);
  EXPECT_FALSE(v.supply[v.supply.size() - 2].output_on);
}

nlohmann::json Json(const std::string& path) { return nlohmann::json::parse(ReadFile(path)); }

TEST_F(RunCli, CompletesWithCampaignJsonAsCliMdPinsIt) {
  const std::string plan = Write("plan.toml", kPlan);
  const std::string out = Path("out");
  auto [code, text] = RunSamara({"run", plan, "--rig", Datasets("rigs/sim_prop.toml"), "--out", out,
                                 "--time-scale", "0", "--yes", "--json", Path("summary.json")},
                                Path("stdout.txt"));
  ASSERT_EQ(code, 0) << text;
  EXPECT_NE(text.find("campaign cli_tare: complete, 3 of 3 runs complete"), std::string::npos)
      << text;
  EXPECT_NE(text.find("0 lost"), std::string::npos) << text;
  // Plain progress lines without a terminal: each run's start and end.
  EXPECT_NE(text.find("run 1/3 slow (tare): 1 steps × 1"), std::string::npos) << text;
  EXPECT_NE(text.find("run 3/3 driven: complete"), std::string::npos) << text;
  EXPECT_NE(text.find("(answered by --yes)"), std::string::npos) << text;
  const nlohmann::json j = Json(out + "/campaign.json");
  EXPECT_EQ(j, Json(Path("summary.json")));
  EXPECT_EQ(j["status"], "complete");
  EXPECT_GT(j["rig_time_s"].get<double>(), 40.0);
  EXPECT_GT(j["wall_time_s"].get<double>(), 0.0);
  ASSERT_EQ(j["runs"].size(), 3u);
  const char* configs[] = {"slow", "fast", "driven"};
  for (int i = 0; i < 3; ++i) {
    const nlohmann::json& r = j["runs"][i];
    EXPECT_EQ(r["config"], configs[i]);
    EXPECT_EQ(r["kind"], i < 2 ? "tare" : "prop");
    EXPECT_TRUE(r["beta_deg"].is_null());
    EXPECT_TRUE(r["wing"].is_string());
    EXPECT_EQ(r["log"], fmt::format("{:03d}_{}.lcm", i + 1, configs[i]));
    EXPECT_EQ(r["lost"], 0);
    const LogView v = ReadLog(out + "/" + r["log"].get<std::string>());
    EXPECT_EQ(v.events, r["messages"].get<uint64_t>());
    EXPECT_EQ(v.read.corrupt_events, 0u);
    ASSERT_FALSE(v.markers.empty());
    EXPECT_EQ(v.markers.back().phase, +samara::run_marker_t::PHASE_DONE);
  }
  // A second --json over an existing file needs --force.
  auto [again, again_text] =
      RunSamara({"run", plan, "--rig", Datasets("rigs/sim_prop.toml"), "--out", Path("out2"),
                 "--time-scale", "0", "--yes", "--json", Path("summary.json")},
                Path("stdout2.txt"));
  EXPECT_EQ(again, 1) << again_text;
  EXPECT_FALSE(fs::exists(Path("out2")));
}

TEST_F(RunCli, PromptsWithoutATerminalOrYesAreRefusedBeforeAnythingMoves) {
  const std::string plan = Write("plan.toml", kPlan);
  auto [code, text] = RunSamara({"run", plan, "--rig", Datasets("rigs/sim_prop.toml"), "--out",
                                 Path("out"), "--time-scale", "0"},
                                Path("stdout.txt"));
  EXPECT_EQ(code, 2) << text;
  EXPECT_NE(text.find("run 1 slow: Remove the propellers: the platform spins alone (tare)"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("run 3 driven: Fit the propellers on the platform"), std::string::npos)
      << text;
  EXPECT_NE(text.find("asks the operator 2 times"), std::string::npos) << text;
  EXPECT_NE(text.find("--yes"), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(Path("out")));
}

TEST_F(RunCli, OnATerminalPromptsAreAnsweredAndTheProgressLineRuns) {
  const std::string plan = Write("plan.toml", kPlan);
  int master = -1;
  const pid_t pid = forkpty(&master, nullptr, nullptr, nullptr);
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string cli = SAMARA_CLI_PATH, rig = Datasets("rigs/sim_prop.toml"),
                      out = Path("out");
    execl(cli.c_str(), cli.c_str(), "run", plan.c_str(), "--rig", rig.c_str(), "--out", out.c_str(),
          "--time-scale", "20", static_cast<char*>(nullptr));
    _exit(127);
  }
  // Answer both prompts with Enter as they appear, reading everything.
  std::string screen;
  int answered = 0;
  const auto end = Clock::now() + std::chrono::seconds(60);
  int status = 0;
  bool exited = false;
  while (Clock::now() < end) {
    char buf[4096];
    fcntl(master, F_SETFL, O_NONBLOCK);
    const ssize_t n = read(master, buf, sizeof buf);
    if (n > 0) screen.append(buf, static_cast<size_t>(n));
    size_t prompts = 0;
    for (size_t at = 0; (at = screen.find("Press Enter when done", at)) != std::string::npos; ++at)
      ++prompts;
    if (static_cast<int>(prompts) > answered) {
      (void)!write(master, "\n", 1);
      ++answered;
    }
    if (waitpid(pid, &status, WNOHANG) == pid) {
      exited = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (!exited) {
    kill(pid, SIGKILL);
    waitpid(pid, nullptr, 0);
  }
  close(master);
  ASSERT_TRUE(exited) << screen;
  EXPECT_EQ(WEXITSTATUS(status), 0) << screen;
  EXPECT_EQ(answered, 2) << screen;
  EXPECT_NE(screen.find(">>> run 1/3 slow: Remove the propellers"), std::string::npos) << screen;
  // The progress line, rewritten in place: run i/N, step, elapsed, ETA, speed, force, power.
  EXPECT_NE(screen.find("\r\033[2Krun 2/3 fast | step "), std::string::npos) << screen;
  EXPECT_NE(screen.find(" elapsed, ETA "), std::string::npos) << screen;
  EXPECT_NE(screen.find("rad/s  F "), std::string::npos) << screen;
  EXPECT_NE(screen.find("  P "), std::string::npos) << screen;
  EXPECT_EQ(Json(Path("out/campaign.json"))["status"], "complete");
}

TEST_F(RunCli, OperatorStopsAtAPromptExit130) {
  const std::string plan = Write("plan.toml", kPlan);
  int master = -1;
  const pid_t pid = forkpty(&master, nullptr, nullptr, nullptr);
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string cli = SAMARA_CLI_PATH, rig = Datasets("rigs/sim_prop.toml"),
                      out = Path("out");
    execl(cli.c_str(), cli.c_str(), "run", plan.c_str(), "--rig", rig.c_str(), "--out", out.c_str(),
          "--time-scale", "0", static_cast<char*>(nullptr));
    _exit(127);
  }
  std::string screen;
  bool sent = false;
  int status = 0;
  const auto end = Clock::now() + std::chrono::seconds(60);
  bool exited = false;
  fcntl(master, F_SETFL, O_NONBLOCK);
  while (Clock::now() < end && !exited) {
    char buf[4096];
    const ssize_t n = read(master, buf, sizeof buf);
    if (n > 0) screen.append(buf, static_cast<size_t>(n));
    if (!sent && screen.find("Press Enter when done") != std::string::npos) {
      (void)!write(master, "q\n", 2);
      sent = true;
    }
    exited = waitpid(pid, &status, WNOHANG) == pid;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (!exited) {
    kill(pid, SIGKILL);
    waitpid(pid, nullptr, 0);
  }
  close(master);
  ASSERT_TRUE(exited) << screen;
  EXPECT_EQ(WEXITSTATUS(status), 130) << screen;
  const nlohmann::json j = Json(Path("out/campaign.json"));
  EXPECT_EQ(j["status"], "aborted");
  EXPECT_TRUE(j["runs"].empty());  // nothing ran
}

// Every stop signal mid-campaign: the run in progress ends in the safe
// stop, campaign.json says aborted, every log reads, exit 128 + signal.
class RunCliSignal : public RunCli, public ::testing::WithParamInterface<int> {};

TEST_P(RunCliSignal, StopsMidCampaignSafelyWithEveryLogReadable) {
  const int sig = GetParam();
  const std::string plan = Write("plan.toml", kPlan);
  const std::string out = Path("out");
  // At 10× the runs take 1.25, 1.75 and 2.7 s of wall time.
  const pid_t pid = Spawn({SAMARA_CLI_PATH, "run", plan, "--rig", Datasets("rigs/sim_prop.toml"),
                           "--out", out, "--time-scale", "10", "--yes"},
                          Path("stdout.txt"));
  // Wait until the third run is under way (campaign.json lists it running).
  const auto end = Clock::now() + std::chrono::seconds(60);
  bool third = false;
  while (Clock::now() < end && !third) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    try {
      const nlohmann::json j = Json(out + "/campaign.json");
      third = j["runs"].size() == 3 && j["runs"][2]["status"] == "running";
    } catch (...) {
    }
  }
  ASSERT_TRUE(third) << ReadFile(Path("stdout.txt"));
  std::this_thread::sleep_for(
      std::chrono::milliseconds(1200));  // into its steps: supply on, platform turning
  kill(pid, sig);
  const Ending e = WaitEnd(pid);
  const std::string text = ReadFile(Path("stdout.txt"));
  ASSERT_TRUE(e.exited) << text;
  EXPECT_EQ(e.code, 128 + sig) << text;
  EXPECT_NE(text.find("stopped by SIG"), std::string::npos) << text;
  const nlohmann::json j = Json(out + "/campaign.json");
  EXPECT_EQ(j["status"], "aborted");
  EXPECT_EQ(j["in_progress"], false);
  ASSERT_EQ(j["runs"].size(), 3u);
  EXPECT_EQ(j["runs"][0]["status"], "complete");
  EXPECT_EQ(j["runs"][2]["status"], "aborted");
  for (int i = 0; i < 3; ++i) {
    const LogView v = ReadLog(out + "/" + j["runs"][i]["log"].get<std::string>());
    EXPECT_EQ(v.events, j["runs"][i]["messages"].get<uint64_t>());
    ExpectSafeEnd(v);
  }
  const LogView cut = ReadLog(out + "/003_driven.lcm");
  bool was_on = false;
  for (const auto& s : cut.supply) was_on = was_on || s.output_on;
  EXPECT_TRUE(was_on);  // the stop came while the motors were driven
  // --resume completes the campaign.
  auto [code, resumed] = RunSamara({"run", plan, "--rig", Datasets("rigs/sim_prop.toml"), "--out",
                                    out, "--time-scale", "0", "--yes", "--resume"},
                                   Path("stdout2.txt"));
  EXPECT_EQ(code, 0) << resumed;
  EXPECT_EQ(Json(out + "/campaign.json")["status"], "complete");
  EXPECT_TRUE(fs::exists(out + "/003_driven.retry1.lcm"));
}

INSTANTIATE_TEST_SUITE_P(EveryStopSignal, RunCliSignal,
                         ::testing::Values(SIGINT, SIGTERM, SIGHUP, SIGQUIT),
                         [](const ::testing::TestParamInfo<int>& p) {
                           switch (p.param) {
                             case SIGINT:
                               return std::string("SIGINT");
                             case SIGTERM:
                               return std::string("SIGTERM");
                             case SIGHUP:
                               return std::string("SIGHUP");
                             default:
                               return std::string("SIGQUIT");
                           }
                         });

// The reader of the output goes away (`samara run ... | head`): a stop
// request of its own, safe stop, exit 141.
TEST_F(RunCli, ClosedOutputPipeStopsSafelyExit141) {
  const std::string plan = Write("plan.toml", kPlan);
  const std::string out = Path("out");
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  const pid_t pid = fork();
  if (pid == 0) {
    dup2(fds[1], 1);
    dup2(fds[1], 2);
    close(fds[0]);
    close(fds[1]);
    for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGPIPE}) signal(sig, SIG_DFL);
    const std::string cli = SAMARA_CLI_PATH, rig = Datasets("rigs/sim_prop.toml");
    execl(cli.c_str(), cli.c_str(), "run", plan.c_str(), "--rig", rig.c_str(), "--out", out.c_str(),
          "--time-scale", "10", "--yes", static_cast<char*>(nullptr));
    _exit(127);
  }
  close(fds[1]);
  // Read until the second run starts, then go away like `head` does (the
  // output left unread meanwhile fits in the pipe).
  std::string seen;
  const auto end = Clock::now() + std::chrono::seconds(60);
  while (Clock::now() < end && seen.find("run 2/3 fast (tare)") == std::string::npos) {
    char buf[1024];
    const ssize_t n = read(fds[0], buf, sizeof buf);
    if (n <= 0) break;
    seen.append(buf, static_cast<size_t>(n));
  }
  std::this_thread::sleep_for(
      std::chrono::milliseconds(600));  // into the run: the platform turning
  close(fds[0]);
  const Ending e = WaitEnd(pid);
  ASSERT_TRUE(e.exited) << seen;
  EXPECT_EQ(e.code, 141) << seen;
  const nlohmann::json j = Json(out + "/campaign.json");
  EXPECT_EQ(j["status"], "aborted");
  ASSERT_EQ(j["runs"].size(), 2u);
  EXPECT_EQ(j["runs"][1]["status"], "aborted");
  ExpectSafeEnd(ReadLog(out + "/002_fast.lcm"));
}

TEST_F(RunCli, DeviceFaultExit4ThenResumeCompletes) {
  const std::string plan = Write("plan.toml", kPlan);
  std::string rig = ReadFile(Datasets("rigs/sim_prop.toml"));
  // The load cell stops answering 13 s into a run (one read per 10 ms):
  // the first run (10 s) completes, the second (16 s) faults.
  rig.replace(rig.find("rate_Hz = 1000"), 14, "rate_Hz = 1000\nfault_stop_after_reads = 1300");
  const std::string faulty = Write("faulty.toml", rig);
  const std::string out = Path("out");
  auto [code, text] =
      RunSamara({"run", plan, "--rig", faulty, "--out", out, "--time-scale", "0", "--yes"},
                Path("stdout.txt"));
  EXPECT_EQ(code, 4) << text;
  EXPECT_NE(text.find("load_cell"), std::string::npos) << text;
  nlohmann::json j = Json(out + "/campaign.json");
  EXPECT_EQ(j["status"], "fault");
  ASSERT_EQ(j["runs"].size(), 2u);
  EXPECT_EQ(j["runs"][1]["status"], "fault");
  ExpectSafeEnd(ReadLog(out + "/002_fast.lcm"));
  // Without --resume the folder is not started over.
  auto [refused, refused_text] = RunSamara({"run", plan, "--rig", Datasets("rigs/sim_prop.toml"),
                                            "--out", out, "--time-scale", "0", "--yes"},
                                           Path("stdout2.txt"));
  EXPECT_EQ(refused, 1) << refused_text;
  EXPECT_NE(refused_text.find("--resume"), std::string::npos) << refused_text;
  auto [resumed, resumed_text] = RunSamara({"run", plan, "--rig", Datasets("rigs/sim_prop.toml"),
                                            "--out", out, "--time-scale", "0", "--yes", "--resume"},
                                           Path("stdout3.txt"));
  EXPECT_EQ(resumed, 0) << resumed_text;
  j = Json(out + "/campaign.json");
  EXPECT_EQ(j["status"], "complete");
  EXPECT_EQ(j["runs"].size(), 4u);
  EXPECT_TRUE(fs::exists(out + "/002_fast.lcm"));  // the partial log is kept
}

TEST_F(RunCli, PlanErrorsNameFileLineColumn) {
  const std::string plan = Write("bad.toml", std::string(kPlan) +
                                                 "[[configs]]\nkind = \"tare\"\nconfig = \"x\"\n"
                                                 "rates_rad_per_s = [10.0]\nmesure_s = 3\n");
  auto [code, text] = RunSamara(
      {"run", plan, "--rig", Datasets("rigs/sim_prop.toml"), "--out", Path("out"), "--yes"},
      Path("stdout.txt"));
  EXPECT_EQ(code, 1) << text;
  EXPECT_NE(text.find(plan + ":25:12: configs[3].mesure_s: unknown key"), std::string::npos)
      << text;
  // Beyond the rig's limits.
  const std::string fast = Write("fast.toml", std::string(kPlan) +
                                                  "[[configs]]\nkind = \"tare\"\nconfig = \"x\"\n"
                                                  "settle_s = 6\nrates_rad_per_s = [50.0]\n");
  auto [code2, text2] = RunSamara(
      {"run", fast, "--rig", Datasets("rigs/sim_prop.toml"), "--out", Path("out"), "--yes"},
      Path("stdout2.txt"));
  EXPECT_EQ(code2, 1) << text2;
  EXPECT_NE(text2.find(fast + ":25:20: configs[3].rates_rad_per_s[0]: 50 rad/s exceeds"),
            std::string::npos)
      << text2;
  EXPECT_FALSE(fs::exists(Path("out")));
}

TEST_F(RunCli, TwoInvocationsGiveBitIdenticalLogs) {
  const std::string plan = Write("plan.toml", kPlan);
  for (const char* out : {"a", "b"}) {
    auto [code, text] = RunSamara({"run", plan, "--rig", Datasets("rigs/sim_prop.toml"), "--out",
                                   Path(out), "--time-scale", "0", "--yes"},
                                  Path(std::string(out) + ".txt"));
    ASSERT_EQ(code, 0) << text;
  }
  for (const char* log : {"001_slow.lcm", "002_fast.lcm", "003_driven.lcm"}) {
    const std::string a = ReadFile(Path(std::string("a/") + log));
    EXPECT_GT(a.size(), 100000u);
    EXPECT_TRUE(a == ReadFile(Path(std::string("b/") + log))) << log;
  }
}

// `samara run --url` recorded by Debian's lcm-logger and by `samara log`:
// each log describes itself — session with rig file and resolved plan
// (geometry inlined) — with no other file.
TEST_F(RunCli, RecordedByLcmLoggerTheLogCarriesRigAndResolvedPlan) {
  if (std::string(LCM_LOGGER_PATH).empty())
    GTEST_SKIP() << "lcm-logger was not found when the build was configured";
  const std::string url = "udpm://239.255.76.67:7717?ttl=0";
  const std::string plan_text = std::string(R"([campaign]
name = "logger_wing"
geometry = ")") + Datasets("sysid/wing/geometry.csv") +
                                R"("
[[configs]]
kind = "wing"
wing = "w3"
beta_deg = [20, 30]
rest_s = 1.0
settle_s = 3.0
measure_s = 2.0
rates_rad_per_s = [15.708]
)";
  const std::string plan = Write("plan.toml", plan_text);
  const std::string lcm_log = Path("lcm-logger.lcm");
  // A 4 MB receive buffer (capped at net.core.rmem_max): with the default
  // 208 KB, a logger starved for a second on a loaded machine drops datagrams.
  const pid_t logger =
      Spawn({LCM_LOGGER_PATH, "-q", "--lcm-url=" + url + "&recv_buf_size=4194304", lcm_log}, Path("logger.txt"));
  const std::string samara_log = Path("samara-log.lcm");
  const pid_t recorder =
      Spawn({SAMARA_CLI_PATH, "log", "--out", samara_log, "--url", url}, Path("recorder.txt"));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // lcm-logger subscribed
  // Paced (2x) so that lcm-logger, which drops when its queue fills, keeps up.
  auto [code, text] = RunSamara({"run", plan, "--rig", Datasets("rigs/sim_wing.toml"), "--out",
                                 Path("out"), "--time-scale", "2", "--yes", "--url", url},
                                Path("stdout.txt"));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  kill(logger, SIGINT);
  kill(recorder, SIGINT);
  WaitEnd(logger);
  WaitEnd(recorder);
  ASSERT_EQ(code, 0) << text;
  for (const std::string& path : {lcm_log, samara_log}) {
    SCOPED_TRACE(path);
    const LogView v = ReadLog(path);
    ASSERT_FALSE(v.sessions.empty()) << ReadFile(Path("logger.txt"));
    samara::Result<samara::campaign::Plan> want = samara::campaign::LoadPlan(plan);
    ASSERT_TRUE(want.ok());
    const std::string rig_text = ReadFile(Datasets("rigs/sim_wing.toml"));
    for (const samara::session_info_t& s : v.sessions) {
      EXPECT_EQ(s.command, "run");
      EXPECT_EQ(s.rig_file_toml, rig_text);
      EXPECT_EQ(s.plan_toml, want->resolved_toml);
      EXPECT_NE(s.pid, 0);  // a live session on a URL names its process
      EXPECT_EQ(s.session_id, v.sessions.front().session_id);
    }
    // The plan replays from the log alone: geometry inlined.
    samara::Result<samara::campaign::Plan> from_log =
        samara::campaign::ParsePlan(v.sessions.front().plan_toml, "log", "/nonexistent");
    ASSERT_TRUE(from_log.ok()) << from_log.status().ToString();
    EXPECT_EQ(samara::campaign::PlanFingerprint(*from_log),
              samara::campaign::PlanFingerprint(*want));
    ASSERT_NE(from_log->Wing("w3"), nullptr);
    // Both runs' markers, under the one session.
    std::set<std::string> configs;
    for (const auto& m : v.markers) {
      EXPECT_EQ(m.session_id, v.sessions.front().session_id);
      configs.insert(m.config);
      // Settled from the data (the plan's default), and the marker says so.
      if (m.phase == samara::run_marker_t::PHASE_MEASURE) {
        EXPECT_EQ(m.settled, +samara::run_marker_t::SETTLED_YES);
        EXPECT_GE(m.settle_time_s, 3.0);
      }
    }
    EXPECT_EQ(configs, (std::set<std::string>{"w3_b20", "w3_b30"}));
    EXPECT_GT(v.count.at(samara::channels::kForceTorque), 1000u);
  }
  // samara's own logs hold the same session.
  const LogView own = ReadLog(Path("out/001_w3_b20.lcm"));
  ASSERT_FALSE(own.sessions.empty());
  EXPECT_EQ(own.sessions.front().session_id, ReadLog(lcm_log).sessions.front().session_id);
}

// One URL carries one rig: `samara run --url` is refused where a drive is
// publishing, before anything moves or is written.
TEST_F(RunCli, BusyUrlIsRefusedBeforeAnythingMoves) {
  const std::string url = "udpm://239.255.76.67:7718?ttl=0";
  const pid_t drive = Spawn({SAMARA_CLI_PATH, "drive", Datasets("rigs/sim_wing.toml"), "--url", url,
                             "--time-scale", "1", "--quiet"},
                            Path("drive.txt"));
  std::this_thread::sleep_for(
      std::chrono::milliseconds(2500));  // its own presence window, then publishing
  const std::string plan = Write("plan.toml", kPlan);
  auto [code, text] = RunSamara({"run", plan, "--rig", Datasets("rigs/sim_prop.toml"), "--out",
                                 Path("out"), "--time-scale", "0", "--yes", "--url", url},
                                Path("stdout.txt"));
  kill(drive, SIGINT);
  const Ending d = WaitEnd(drive);
  EXPECT_EQ(code, 1) << text;
  EXPECT_NE(text.find("already carries a rig: rig 'sim_wing'"), std::string::npos) << text;
  EXPECT_NE(text.find("nothing was moved"), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(Path("out")));
  EXPECT_EQ(d.code, 130) << ReadFile(Path("drive.txt"));
}

// A TCP socket listening on 127.0.0.1 at a free port (the kernel's choice).
int ListenOnFreeLoopbackPort(int* port) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  if (fd < 0 || bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || listen(fd, 4) != 0) {
    if (fd >= 0) close(fd);
    return -1;
  }
  socklen_t n = sizeof a;
  getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n);
  *port = ntohs(a.sin_port);
  return fd;
}

int FreeLoopbackPort() {
  int port = 0;
  const int fd = ListenOnFreeLoopbackPort(&port);
  if (fd >= 0) close(fd);
  return port;
}

uint64_t DashboardMessages(const std::string& text, int port, uint64_t* lost) {
  const std::string head = fmt::format("dashboard http://127.0.0.1:{}/: ", port);
  const size_t at = text.find(head);
  if (at == std::string::npos) return 0;
  unsigned long long messages = 0, by_sequence = 0;
  if (std::sscanf(text.c_str() + at + head.size(), "%llu messages (%llu lost by sequence", &messages,
                  &by_sequence) != 2)
    return 0;
  *lost = by_sequence;
  return messages;
}

// The page's state polled while the campaign runs: the dashboard saw the
// runs' messages (on the rig clock of a run, per-channel counts never above
// what the logs hold, nothing lost), the campaign's progress run by run,
// and exactly as many messages in all as campaign.json records.
TEST_F(RunCli, DashboardServesTheCampaignLiveWithEveryMessage) {
  const std::string plan = Write("plan.toml", kPlan);
  const std::string out = Path("out");
  const int port = FreeLoopbackPort();
  ASSERT_GT(port, 0);
  const std::string address = fmt::format("127.0.0.1:{}", port);
  // At 10× the three runs take ≈ 1.3, 1.8 and 2.7 s of wall time.
  const pid_t pid =
      Spawn({SAMARA_CLI_PATH, "run", plan, "--rig", Datasets("rigs/sim_prop.toml"), "--out", out,
             "--time-scale", "10", "--yes", "--no-report", "--dashboard", address},
            Path("stdout.txt"));
  std::vector<nlohmann::json> states;
  httplib::Client client("127.0.0.1", port);
  client.set_connection_timeout(std::chrono::seconds(1));
  client.set_read_timeout(std::chrono::seconds(5));
  int status = 0;
  bool exited = false;
  const auto end = Clock::now() + std::chrono::seconds(120);
  while (Clock::now() < end) {
    if (waitpid(pid, &status, WNOHANG) == pid) {
      exited = true;
      break;
    }
    if (auto r = client.Get("/api/state"); r && r->status == 200) {
      nlohmann::json j = nlohmann::json::parse(r->body, nullptr, false);
      if (!j.is_discarded()) states.push_back(std::move(j));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (!exited) {
    kill(pid, SIGKILL);
    waitpid(pid, nullptr, 0);
  }
  const std::string text = ReadFile(Path("stdout.txt"));
  ASSERT_TRUE(exited) << text;
  ASSERT_TRUE(WIFEXITED(status)) << text;
  ASSERT_EQ(WEXITSTATUS(status), 0) << text;
  EXPECT_NE(text.find("dashboard serving http://" + address + "/"), std::string::npos) << text;

  const nlohmann::json j = Json(out + "/campaign.json");
  ASSERT_EQ(j["status"], "complete");
  ASSERT_EQ(j["runs"].size(), 3u);
  uint64_t recorded = 0;
  std::map<std::string, uint64_t> log_count;
  for (const nlohmann::json& r : j["runs"]) {
    recorded += r["messages"].get<uint64_t>();
    const LogView v = ReadLog(out + "/" + r["log"].get<std::string>());
    for (const auto& [channel, n] : v.count) log_count[channel] += n;
  }
  uint64_t lost = 1;
  EXPECT_EQ(DashboardMessages(text, port, &lost), recorded) << text;
  EXPECT_EQ(lost, 0u) << text;

  // Polled while it ran: a few snapshots a second for ≈ 6 s.
  ASSERT_GE(states.size(), 20u) << text;
  std::map<std::string, uint64_t> previous;
  std::set<int> runs_seen;
  std::set<std::string> configs_seen;
  int with_messages = 0;
  for (const nlohmann::json& s : states) {
    uint64_t total = 0;
    for (const auto& [channel, c] : s["channels"].items()) {
      const uint64_t n = c["count"].get<uint64_t>();
      total += n;
      EXPECT_EQ(c["lost"], 0) << channel;
      EXPECT_EQ(c["malformed"], 0) << channel;
      ASSERT_TRUE(log_count.count(channel)) << channel << " is in no log";
      EXPECT_LE(n, log_count[channel]) << channel;
      EXPECT_GE(n, previous[channel]) << channel;
      previous[channel] = n;
    }
    if (total == 0) continue;
    ++with_messages;
    // The latest message is on the rig clock of one of the runs.
    const int64_t utime = s["utime"].get<int64_t>();
    bool in_a_run = false;
    for (const nlohmann::json& r : j["runs"]) {
      in_a_run = in_a_run || (utime >= r["start_utime"].get<int64_t>() &&
                              utime <= r["end_utime"].get<int64_t>());
    }
    EXPECT_TRUE(in_a_run) << utime;
    if (s["campaign_progress"].is_object()) {
      const nlohmann::json& p = s["campaign_progress"];
      EXPECT_EQ(p["runs"], 3);
      const int run = p["run"].get<int>();
      ASSERT_TRUE(run >= 1 && run <= 3) << p;
      EXPECT_EQ(p["config"], j["runs"][run - 1]["config"]) << p;
      runs_seen.insert(run);
    }
    if (s["config"].is_string()) configs_seen.insert(s["config"].get<std::string>());
  }
  EXPECT_GE(with_messages, 15);
  EXPECT_EQ(runs_seen, (std::set<int>{1, 2, 3}));
  EXPECT_EQ(configs_seen, (std::set<std::string>{"slow", "fast", "driven"}));
  // Stopped with the campaign: nothing listens any more.
  EXPECT_FALSE(client.Get("/api/state"));
}

// As fast as the simulation goes: the dashboard, fed in-process, still
// counts every message and loses none.
TEST_F(RunCli, DashboardAtTimeScaleZeroLosesNothing) {
  const std::string plan = Write("plan.toml", kPlan);
  const int port = FreeLoopbackPort();
  ASSERT_GT(port, 0);
  auto [code, text] = RunSamara(
      {"run", plan, "--rig", Datasets("rigs/sim_prop.toml"), "--out", Path("out"), "--time-scale",
       "0", "--yes", "--no-report", "--dashboard", fmt::format("127.0.0.1:{}", port)},
      Path("stdout.txt"));
  ASSERT_EQ(code, 0) << text;
  uint64_t recorded = 0;
  const nlohmann::json j = Json(Path("out/campaign.json"));
  for (const nlohmann::json& r : j["runs"]) recorded += r["messages"].get<uint64_t>();
  EXPECT_GT(recorded, 10000u);
  uint64_t lost = 1;
  EXPECT_EQ(DashboardMessages(text, port, &lost), recorded) << text;
  EXPECT_EQ(lost, 0u) << text;
}

TEST_F(RunCli, DashboardOnABusyPortIsRefusedBeforeAnythingMoves) {
  int port = 0;
  const int busy = ListenOnFreeLoopbackPort(&port);
  ASSERT_GE(busy, 0);
  const std::string plan = Write("plan.toml", kPlan);
  auto [code, text] = RunSamara(
      {"run", plan, "--rig", Datasets("rigs/sim_prop.toml"), "--out", Path("out"), "--time-scale",
       "0", "--yes", "--dashboard", fmt::format("127.0.0.1:{}", port)},
      Path("stdout.txt"));
  close(busy);
  EXPECT_EQ(code, 1) << text;
  EXPECT_NE(text.find(fmt::format("--dashboard: cannot listen on 127.0.0.1:{}", port)),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("nothing was moved"), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(Path("out")));
  // A malformed address is a usage error, before anything moves too.
  auto [usage, usage_text] =
      RunSamara({"run", plan, "--rig", Datasets("rigs/sim_prop.toml"), "--out", Path("out"),
                 "--yes", "--dashboard", "127.0.0.1:99999"},
                Path("stdout2.txt"));
  EXPECT_EQ(usage, 2) << usage_text;
  EXPECT_NE(usage_text.find("--dashboard"), std::string::npos) << usage_text;
  EXPECT_FALSE(fs::exists(Path("out")));
}

TEST_F(RunCli, HelpListsTheDashboardOption) {
  auto [code, text] = RunSamara({"run", "--help"}, Path("stdout.txt"));
  EXPECT_EQ(code, 0) << text;
  EXPECT_NE(text.find("--dashboard [HOST:PORT]"), std::string::npos) << text;
  EXPECT_NE(text.find("live page"), std::string::npos) << text;
}

// A stop signal with a browser following the stream: the safe stop runs to
// its end, the stream is closed, exit 128 + the signal.
TEST_F(RunCli, DashboardWithAStreamClientStillStopsSafelyOnSignal) {
  const std::string plan = Write("plan.toml", kPlan);
  const std::string out = Path("out");
  const int port = FreeLoopbackPort();
  ASSERT_GT(port, 0);
  const pid_t pid = Spawn({SAMARA_CLI_PATH, "run", plan, "--rig", Datasets("rigs/sim_prop.toml"),
                           "--out", out, "--time-scale", "10", "--yes", "--dashboard",
                           fmt::format("127.0.0.1:{}", port)},
                          Path("stdout.txt"));
  std::atomic<int> events{0};
  std::atomic<bool> stream_done{false};
  std::thread stream([&] {
    const auto end = Clock::now() + std::chrono::seconds(60);
    while (events == 0 && Clock::now() < end) {
      httplib::Client c("127.0.0.1", port);
      c.set_read_timeout(std::chrono::seconds(5));
      c.Get("/api/stream", [&](const char* data, size_t n) {
        for (size_t k = 0; k + 5 < n; ++k) events += std::string_view(data + k, 6) == "data: ";
        return true;
      });
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    stream_done = true;
  });
  // Into the second run's steps (the page says so: its markers arrived,
  // so its devices run), with the stream following.
  httplib::Client client("127.0.0.1", port);
  client.set_connection_timeout(std::chrono::seconds(1));
  const auto end = Clock::now() + std::chrono::seconds(60);
  bool second = false;
  while (Clock::now() < end && !(second && events > 5)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (auto r = client.Get("/api/state"); r && r->status == 200) {
      const nlohmann::json s = nlohmann::json::parse(r->body, nullptr, false);
      second = !s.is_discarded() && s["campaign_progress"].is_object() &&
               s["campaign_progress"]["run"] == 2 && s["config"] == "fast" &&
               (s["phase"] == "settle" || s["phase"] == "measure");
    }
  }
  kill(pid, SIGTERM);
  const Ending e = WaitEnd(pid);
  stream.join();
  const std::string text = ReadFile(Path("stdout.txt"));
  ASSERT_TRUE(second) << text;
  EXPECT_GT(events, 5);
  EXPECT_TRUE(stream_done);
  ASSERT_TRUE(e.exited) << text;
  EXPECT_EQ(e.code, 128 + SIGTERM) << text;
  const nlohmann::json j = Json(out + "/campaign.json");
  EXPECT_EQ(j["status"], "aborted");
  ASSERT_EQ(j["runs"].size(), 2u) << text;
  EXPECT_EQ(j["runs"][1]["status"], "aborted");
  for (int i = 0; i < 2; ++i) {
    const LogView v = ReadLog(out + "/" + j["runs"][i]["log"].get<std::string>());
    EXPECT_EQ(v.events, j["runs"][i]["messages"].get<uint64_t>());
    ExpectSafeEnd(v);
  }
  // The stop came while the platform turned.
  double fastest = 0.0;
  for (const auto& t : ReadLog(out + "/002_fast.lcm").turntable)
    fastest = std::max(fastest, std::abs(t.rate_rad_per_s));
  EXPECT_GT(fastest, 1.0);
}

// The log's disk "fills" mid-run (a file-size limit on the process, so
// campaign.json, far smaller, can still be written; SIGXFSZ ignored, so the
// write fails with EFBIG): the run ends as a fault at the next tick, the rig
// stopped safely, exit 4, the run marked failed with the file and the
// system's reason.
TEST_F(RunCli, ARecordingFailureMidRunIsAFaultExit4) {
  const std::string plan = Write("plan.toml", kPlan);
  const std::string out = Path("out");
  const pid_t pid = fork();
  if (pid == 0) {
    const int o = open(Path("stdout.txt").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(o, 1);
    dup2(o, 2);
    signal(SIGXFSZ, SIG_IGN);
    rlimit r{};
    getrlimit(RLIMIT_FSIZE, &r);
    r.rlim_cur = 100'000;
    setrlimit(RLIMIT_FSIZE, &r);
    // At 2x (not as fast as possible, where the simulation outruns the
    // writer thread and the whole run is queued before the first write).
    execl(SAMARA_CLI_PATH, SAMARA_CLI_PATH, "run", plan.c_str(), "--rig",
          Datasets("rigs/sim_prop.toml").c_str(), "--out", out.c_str(), "--time-scale", "2",
          "--yes", "--no-report", static_cast<char*>(nullptr));
    _exit(127);
  }
  const Ending e = WaitEnd(pid, std::chrono::seconds(120));
  const std::string text = ReadFile(Path("stdout.txt"));
  ASSERT_TRUE(e.exited) << text;
  EXPECT_EQ(e.code, 4) << text;
  const nlohmann::json j = Json(out + "/campaign.json");
  EXPECT_EQ(j["status"], "fault");
  ASSERT_EQ(j["runs"].size(), 1u) << j.dump(1);
  const nlohmann::json& r = j["runs"][0];
  EXPECT_EQ(r["status"], "fault");
  const std::string log = out + "/001_slow.lcm";
  const std::string faults = r["faults"].dump();
  EXPECT_NE(faults.find("recording " + log + " failed"), std::string::npos) << faults;
  EXPECT_NE(faults.find("File too large"), std::string::npos) << faults;
  EXPECT_NE(text.find("File too large"), std::string::npos) << text;
  // Ended within a flush interval of the failure (≈ 2 s of rig time in),
  // not at the end of its 10 s schedule.
  EXPECT_LT(r["rig_time_s"].get<double>(), 8.0) << r.dump(1);
  EXPECT_LT(r["steps_complete"].get<int>(), r["steps_planned"].get<int>());
  // What was written before the failure is a readable log.
  const LogView v = ReadLog(log);
  EXPECT_GT(v.events, 100u);
  EXPECT_EQ(v.read.corrupt_events, 0u);
}

// "Threads:" and "VmRSS:" (kB) of a live process.
std::pair<int, long> ThreadsAndRssKb(pid_t pid) {
  std::ifstream in(fmt::format("/proc/{}/status", pid));
  int threads = -1;
  long rss = -1;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("Threads:", 0) == 0) threads = std::stoi(line.substr(8));
    if (line.rfind("VmRSS:", 0) == 0) rss = std::stol(line.substr(6));
  }
  return {threads, rss};
}

std::string RawLoopback(int port, const std::string& request) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  timeval tv{10, 0};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
  std::string out;
  if (connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 &&
      send(fd, request.data(), request.size(), MSG_NOSIGNAL) ==
          static_cast<ssize_t>(request.size())) {
    char buf[4096];
    for (ssize_t n; (n = read(fd, buf, sizeof buf)) > 0;) out.append(buf, static_cast<size_t>(n));
  }
  close(fd);
  return out;
}

// 200 hostile clients on the campaign's dashboard: half send a request a
// byte every half second (each byte within any per-read timeout, the
// request never ended), half connect and send nothing. The control
// process's threads stay as many as before, every slow client is dropped,
// a well-behaved client still reads /api/state, a rebinding page's Host is
// refused, and the campaign completes.
TEST_F(RunCli, DashboardUnder200SlowClientsKeepsTheCampaignAndItsThreadsBounded) {
  const std::string plan = Write("plan.toml", kPlan);
  const std::string out = Path("out");
  const int port = FreeLoopbackPort();
  ASSERT_GT(port, 0);
  // At 2× the three runs take ≈ 23 s of wall time.
  const pid_t pid = Spawn({SAMARA_CLI_PATH, "run", plan, "--rig", Datasets("rigs/sim_prop.toml"),
                           "--out", out, "--time-scale", "2", "--yes", "--no-report", "--dashboard",
                           fmt::format("127.0.0.1:{}", port)},
                          Path("stdout.txt"));
  httplib::Client client("127.0.0.1", port);
  client.set_connection_timeout(std::chrono::seconds(2));
  client.set_read_timeout(std::chrono::seconds(10));
  bool up = false;
  for (auto end = Clock::now() + std::chrono::seconds(60); !up && Clock::now() < end;) {
    auto r = client.Get("/api/state");
    up = r && r->status == 200;
    if (!up) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_TRUE(up) << ReadFile(Path("stdout.txt"));
  // Threads before the attack, over a second of the first run.
  int threads_before = 0;
  long rss_before = 0;
  for (int k = 0; k < 10; ++k) {
    const auto [t, rss] = ThreadsAndRssKb(pid);
    threads_before = std::max(threads_before, t);
    rss_before = std::max(rss_before, rss);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_GT(threads_before, 0);

  constexpr int kSlow = 200;
  const std::string request =
      fmt::format("GET /api/state HTTP/1.1\r\nHost: 127.0.0.1:{}\r\n\r\n", port);
  std::vector<int> fds;
  for (int k = 0; k < kSlow; ++k) {
    const int fd = socket(AF_INET, SOCK_STREAM, 0);
    timeval tv{10, 0};
    setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<uint16_t>(port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ASSERT_EQ(connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0) << k;
    fds.push_back(fd);
  }
  const auto attack_start = Clock::now();
  std::atomic<int> slow_open{kSlow};
  std::atomic<bool> attack{true};
  std::thread slowloris([&] {
    std::vector<size_t> sent(kSlow, 0);
    std::vector<bool> gone(kSlow, false);
    while (attack && slow_open > 0) {
      for (int k = 0; k < kSlow; ++k) {
        if (gone[k]) continue;
        char buf[512];
        const ssize_t got = recv(fds[k], buf, sizeof buf, MSG_DONTWAIT);
        if (got >= 0 || (errno != EAGAIN && errno != EWOULDBLOCK)) {
          gone[k] = true;  // answered (503, 408/400) or closed: the server let it go
          --slow_open;
          continue;
        }
        if (k % 2 == 0 && sent[k] + 1 < request.size() &&
            send(fds[k], request.data() + sent[k], 1, MSG_NOSIGNAL | MSG_DONTWAIT) == 1)
          ++sent[k];
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(500));
    }
  });

  int threads_max = 0;
  long rss_max = 0;
  // The first /api/state answered after the attack began; each slow client
  // holds a worker at most the server's request deadline (5 s).
  double good_after_s = -1;
  std::string evil;
  int status = 0;
  bool exited = false;
  for (auto end = Clock::now() + std::chrono::seconds(240); Clock::now() < end;) {
    if (waitpid(pid, &status, WNOHANG) == pid) {
      exited = true;
      break;
    }
    const auto [t, rss] = ThreadsAndRssKb(pid);
    threads_max = std::max(threads_max, t);
    rss_max = std::max(rss_max, rss);
    if (good_after_s < 0) {
      if (auto r = client.Get("/api/state");
          r && r->status == 200 && nlohmann::json::parse(r->body, nullptr, false).is_object())
        good_after_s = std::chrono::duration<double>(Clock::now() - attack_start).count();
    }
    // Until it is answered other than 503 (every worker busy).
    if (evil.empty() || evil.rfind("HTTP/1.1 503", 0) == 0) {
      evil = RawLoopback(
          port, "GET /api/state HTTP/1.1\r\nHost: evil.example\r\nConnection: close\r\n\r\n");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  attack = false;
  slowloris.join();
  const int slow_kept = slow_open;
  for (int fd : fds) close(fd);
  if (!exited) {
    kill(pid, SIGKILL);
    waitpid(pid, nullptr, 0);
  }
  const std::string text = ReadFile(Path("stdout.txt"));
  std::printf(
      "[ measured ] threads before %d, at most %d under %d slow clients; VmRSS before %ld kB, "
      "at most %ld kB; /api/state answered %.1f s into the attack\n",
      threads_before, threads_max, kSlow, rss_before, rss_max, good_after_s);
  ASSERT_TRUE(exited) << text;
  ASSERT_TRUE(WIFEXITED(status)) << text;
  EXPECT_EQ(WEXITSTATUS(status), 0) << text;
  EXPECT_EQ(Json(out + "/campaign.json")["status"], "complete");
  // No thread per client: the server's pool is made at start.
  EXPECT_LE(threads_max, threads_before + 4);
  EXPECT_LT(rss_max, rss_before + 64 * 1024) << "kB";
  EXPECT_EQ(slow_kept, 0) << "slow clients still held when the campaign ended";
  EXPECT_GE(good_after_s, 0.0) << "no /api/state answered while the campaign ran";
  EXPECT_LT(good_after_s, 30.0);
  EXPECT_EQ(evil.rfind("HTTP/1.1 421", 0), 0u) << evil.substr(0, 80);
  EXPECT_EQ(evil.find("\"channels\""), std::string::npos);
}

}  // namespace

// --until-se: four short tare runs on the propeller rig (k_d from each run's
// two speeds), identified after every run.
const char kTarePlan[] = R"([campaign]
name = "until_se"
[settle]
mode = "fixed"
[defaults]
kind = "tare"
rest_s = 1.0
end_rest_s = 1.0
settle_s = 3.0
measure_s = 2.0
rates_rad_per_s = [12.0, 24.0]
[[configs]]
config = "t1"
[[configs]]
config = "t2"
[[configs]]
config = "t3"
[[configs]]
config = "t4"
)";

size_t Count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = 0; (at = text.find(what, at)) != std::string::npos; at += what.size()) ++n;
  return n;
}

// Targets never reached run every run and say which; a target the runs
// reach stops the campaign after the first run whose SE reaches it, the
// later runs not started, every log made intact and the rig safe; --resume
// continues it with the runs made counted.
TEST_F(RunCli, UntilSeStopsOnceEveryTargetIsReachedAndSaysWhenNot) {
  const std::string plan = Write("plan.toml", kTarePlan);
  const std::string rig = Datasets("rigs/sim_prop.toml");
  const std::string all = Path("all");
  auto [code, text] = RunSamara({"run", plan, "--rig", rig, "--out", all, "--time-scale", "0",
                                 "--yes", "--until-se", "k_d=1e-30"},
                                Path("stdout.txt"));
  ASSERT_EQ(code, 0) << text;
  EXPECT_NE(text.find("4 of 4 runs complete"), std::string::npos) << text;
  EXPECT_NE(text.find("ran out of runs before every target standard error was reached: k_d ("),
            std::string::npos)
      << text;
  for (int i = 1; i <= 4; ++i)
    EXPECT_EQ(Count(text, fmt::format("until-se after run {} of 4: k_d ", i)), 1u) << text;
  nlohmann::json j = Json(all + "/campaign.json");
  EXPECT_EQ(j["status"], "complete");
  EXPECT_FALSE(j.contains("stop_reason"));
  EXPECT_EQ(j["until_se"]["all_reached"], false);
  EXPECT_EQ(j["until_se"]["not_reached"], nlohmann::json::array({"k_d"}));
  EXPECT_DOUBLE_EQ(j["until_se"]["targets"]["k_d"].get<double>(), 1e-30);
  const nlohmann::json history = j["until_se"]["history"];
  ASSERT_EQ(history.size(), 4u);
  std::vector<double> se;
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(history[i]["run"], i + 1);
    ASSERT_TRUE(history[i]["se"]["k_d"].is_number()) << history;
    se.push_back(history[i]["se"]["k_d"].get<double>());
    EXPECT_GT(se.back(), 0.0);
  }
  // A target first reached after a later run: the smallest SE of runs 2–4
  // where it is below every earlier one.
  int stop_after = 0;
  for (int i = 1; i < 3 && stop_after == 0; ++i) {
    if (se[i] < *std::min_element(se.begin(), se.begin() + i)) stop_after = i + 1;
  }
  ASSERT_GT(stop_after, 1) << history;  // the SEs of these runs fall at least once
  const double target = se[stop_after - 1];

  const std::string out = Path("out");
  auto [stopped, stopped_text] =
      RunSamara({"run", plan, "--rig", rig, "--out", out, "--time-scale", "0", "--yes",
                 "--until-se", fmt::format("k_d={:.17g}", target), "--json", Path("summary.json")},
                Path("stdout2.txt"));
  ASSERT_EQ(stopped, 0) << stopped_text;
  const std::string reason =
      fmt::format("until-se: every target standard error reached after run {} of 4", stop_after);
  EXPECT_NE(stopped_text.find("campaign until_se: complete, " + reason), std::string::npos)
      << stopped_text;
  EXPECT_NE(stopped_text.find(" reached — every target reached"), std::string::npos)
      << stopped_text;
  j = Json(out + "/campaign.json");
  EXPECT_EQ(j, Json(Path("summary.json")));
  EXPECT_EQ(j["status"], "complete");
  EXPECT_EQ(j["in_progress"], false);
  EXPECT_EQ(j["stop_reason"], reason);
  EXPECT_EQ(j["runs_not_started"], 4 - stop_after);
  EXPECT_EQ(j["until_se"]["all_reached"], true);
  EXPECT_EQ(j["until_se"]["checked_after_run"], stop_after);
  EXPECT_LE(j["until_se"]["se"]["k_d"].get<double>(), target);
  ASSERT_EQ(j["runs"].size(), static_cast<size_t>(stop_after));
  for (int i = 0; i < stop_after; ++i) {
    const nlohmann::json& r = j["runs"][i];
    EXPECT_EQ(r["status"], "complete");
    const std::string log = r["log"].get<std::string>();
    const LogView v = ReadLog(out + "/" + log);
    EXPECT_EQ(v.events, r["messages"].get<uint64_t>());
    ExpectSafeEnd(v);
    EXPECT_EQ(ReadFile(out + "/" + log), ReadFile(all + "/" + log)) << log;  // the same run
  }
  for (int i = stop_after + 1; i <= 4; ++i)
    EXPECT_FALSE(fs::exists(out + fmt::format("/{:03d}_t{}.lcm", i, i)));
  EXPECT_TRUE(fs::exists(out + "/report.html"));

  // --resume continues the stopped campaign; the runs made count from the start.
  auto [resumed, resumed_text] = RunSamara({"run", plan, "--rig", rig, "--out", out, "--time-scale",
                                            "0", "--yes", "--resume", "--until-se", "k_d=1e-30"},
                                           Path("stdout3.txt"));
  ASSERT_EQ(resumed, 0) << resumed_text;
  j = Json(out + "/campaign.json");
  EXPECT_EQ(j["runs"].size(), 4u);
  EXPECT_FALSE(j.contains("stop_reason"));
  ASSERT_EQ(j["until_se"]["history"].size(), 4u);
  EXPECT_DOUBLE_EQ(j["until_se"]["se"]["k_d"].get<double>(), se[3]);
}

TEST_F(RunCli, UntilSeBadTargetsAreAUsageErrorBeforeAnythingMoves) {
  const std::string plan = Write("plan.toml", kTarePlan);
  const std::pair<const char*, const char*> cases[] = {
      {"C_X=1e-5", "unknown parameter 'C_X'"},
      {"k_d=0", "finite and positive"},
      {"k_d=-1e-9", "finite and positive"},
      {"k_d=nan", "finite and positive"},
      {"k_d=inf", "finite and positive"},
      {"k_d=1e-9,k_d=2e-9", "given twice"},
      {"k_d", "neither NAME=SE"},
      {"C_L0=5e-5", "C_L0: the plan has no run that identifies it"},
  };
  for (const auto& [arg, says] : cases) {
    auto [code, text] = RunSamara({"run", plan, "--rig", Datasets("rigs/sim_prop.toml"), "--out",
                                   Path("out"), "--time-scale", "0", "--yes", "--until-se", arg},
                                  Path("stdout.txt"));
    EXPECT_EQ(code, 2) << arg << ": " << text;
    EXPECT_NE(text.find("--until-se: "), std::string::npos) << text;
    EXPECT_NE(text.find(says), std::string::npos) << arg << ": " << text;
    EXPECT_EQ(Count(text, "\n"), 1u) << text;  // one clear line
    EXPECT_FALSE(fs::exists(Path("out")));
  }
}

// One run at one speed: one tare point, k_d without a standard error. The
// campaign is kept and reported, the exit is 3 (a fit that did not identify).
TEST_F(RunCli, UntilSeATargetNeverIdentifiedExits3WithTheCampaignKept) {
  std::string text = kTarePlan;
  text.replace(text.find("[12.0, 24.0]"), 12, "[12.0]");
  text = text.substr(0, text.find("[[configs]]\nconfig = \"t2\""));
  const std::string plan = Write("plan.toml", text);
  const std::string out = Path("out");
  auto [code, said] = RunSamara({"run", plan, "--rig", Datasets("rigs/sim_prop.toml"), "--out", out,
                                 "--time-scale", "0", "--yes", "--until-se", "k_d=1e-3"},
                                Path("stdout.txt"));
  EXPECT_EQ(code, 3) << said;
  EXPECT_NE(said.find("k_d (not identified; target 1.00e-03)"), std::string::npos) << said;
  EXPECT_NE(said.find("until-se after run 1 of 1: k_d not identified yet"), std::string::npos)
      << said;
  const nlohmann::json j = Json(out + "/campaign.json");
  EXPECT_EQ(j["status"], "complete");
  ASSERT_EQ(j["runs"].size(), 1u);
  EXPECT_TRUE(j["until_se"]["se"]["k_d"].is_null());
  ExpectSafeEnd(ReadLog(out + "/001_t1.lcm"));
  EXPECT_TRUE(fs::exists(out + "/report.html"));
}
