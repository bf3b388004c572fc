// Runs the samara binary as a user would: record over host-only multicast,
// stop with SIGINT, export, and the error paths.
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstring>
#include <fstream>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>

#include "apps/samara/exit_codes.h"
#include "lcmtypes/channels.h"
#include "lib/bus/lcm_bus.h"
#include "lib/logio/event_log.h"
#include "samara/log_info_t.hpp"
#include "samara/power_t.hpp"
#include "samara/turntable_state_t.hpp"
#include "test/apps/sysid/cli_runner.h"
#include "test/lib/logio/test_util.h"

namespace samara {
namespace {

namespace fs = std::filesystem;
using logio::testing::Child;
using logio::testing::ReadText;

class LogCliTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = logio::testing::MakeTempDir("logcli"); }
  void TearDown() override { fs::remove_all(dir_); }
  // Runs samara to completion; returns the exit status.
  int Run(const std::vector<std::string>& args) {
    std::vector<std::string> argv = {SAMARA_CLI_PATH};
    argv.insert(argv.end(), args.begin(), args.end());
    Child c(argv, (dir_ / "out.txt").string(), (dir_ / "err.txt").string());
    return c.Wait();
  }
  std::string Out() { return ReadText(dir_ / "out.txt"); }
  std::string Err() { return ReadText(dir_ / "err.txt"); }
  fs::path dir_;
};

size_t CountEvents(const fs::path& p, const std::string& channel, logio::ReadStats* stats) {
  auto r = logio::EventLogReader::Open(p.string());
  if (!r.ok()) return 0;
  logio::LogEvent e;
  size_t n = 0;
  while (true) {
    auto more = (*r)->Next(&e);
    if (!more.ok() || !*more) break;
    n += e.channel == channel;
  }
  *stats = (*r)->stats();
  return n;
}

// A child with a file-size limit (its log "fills the disk" past `bytes`),
// SIGXFSZ ignored so a write past it fails with EFBIG instead of killing it.
pid_t SpawnWithFileSizeLimit(const std::vector<std::string>& argv, rlim_t bytes,
                             const std::string& out, const std::string& err) {
  const pid_t pid = fork();
  if (pid == 0) {
    const int o = open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int e = open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(o, 1);
    dup2(e, 2);
    signal(SIGXFSZ, SIG_IGN);
    rlimit r{};
    getrlimit(RLIMIT_FSIZE, &r);
    r.rlim_cur = bytes;
    setrlimit(RLIMIT_FSIZE, &r);
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execv(args[0], args.data());
    _exit(127);
  }
  return pid;
}

int WaitPid(pid_t pid, double seconds, bool* timed_out) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  int status = 0;
  while (std::chrono::steady_clock::now() < end) {
    if (waitpid(pid, &status, WNOHANG) == pid) {
      *timed_out = false;
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  kill(pid, SIGKILL);
  waitpid(pid, &status, 0);
  *timed_out = true;
  return -1;
}

// `samara log` beside a separate `samara drive`: the logger's disk fills
// mid-run. The logger ends naming the file and the system's reason and
// says so on SAMARA_LOGGER_STATUS; drive hears it, ends the run as a fault
// (exit 4) long before its schedule would, and stops the rig safely.
TEST_F(LogCliTest, ARecordingFailureStopsTheDriveBesideIt) {
  const std::string url = "udpm://239.255.76.67:7719?ttl=0";
  const fs::path log = dir_ / "full.lcm";
  const pid_t logger = SpawnWithFileSizeLimit(
      {SAMARA_CLI_PATH, "log", "--out", log.string(), "--url", url, "--status-s", "0"}, 300'000,
      (dir_ / "log_out.txt").string(), (dir_ / "log_err.txt").string());
  ASSERT_GT(logger, 0);
  auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (ReadText(dir_ / "log_err.txt").find("recording") == std::string::npos &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const auto t0 = std::chrono::steady_clock::now();
  Child drive({SAMARA_CLI_PATH, "drive", std::string(SAMARA_DATASETS_DIR) + "/rigs/sim_wing.toml",
               "--url", url, "--time-scale", "10"},
              (dir_ / "drive_out.txt").string(), (dir_ / "drive_err.txt").string());
  ASSERT_TRUE(drive.started());
  bool logger_hung = true;
  const int logger_code = WaitPid(logger, 120, &logger_hung);
  const int drive_code = drive.Wait();
  const double drive_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::string log_err = ReadText(dir_ / "log_err.txt");
  const std::string drive_text =
      ReadText(dir_ / "drive_out.txt") + ReadText(dir_ / "drive_err.txt");
  ASSERT_FALSE(logger_hung) << log_err;
  EXPECT_EQ(logger_code, cli::kExitBadInput) << log_err;
  EXPECT_NE(log_err.find(log.string()), std::string::npos) << log_err;
  EXPECT_NE(log_err.find("File too large"), std::string::npos) << log_err;
  EXPECT_NE(log_err.find("SAMARA_LOGGER_STATUS"), std::string::npos) << log_err;
  EXPECT_EQ(drive_code, cli::kExitDeviceFault) << drive_text;
  EXPECT_NE(drive_text.find("recording " + log.string() + " failed"), std::string::npos)
      << drive_text;
  EXPECT_NE(drive_text.find("File too large"), std::string::npos) << drive_text;
  EXPECT_NE(drive_text.find("device fault"), std::string::npos) << drive_text;
  // sim_wing's schedule takes well over a minute of wall time at 10x.
  EXPECT_LT(drive_s, 60.0) << drive_text;
  // What the logger wrote before the failure stays readable.
  logio::ReadStats stats;
  EXPECT_GT(CountEvents(log, channels::kForceTorque, &stats), 100u);
  EXPECT_EQ(stats.corrupt_events, 0u);
}

// --force over a complete log: a recording that fails leaves the complete
// log as it was, byte for byte.
TEST_F(LogCliTest, ForceNeverReplacesACompleteLogWithAFailedOne) {
  const std::string url = "udpm://239.255.76.67:7720?ttl=0";
  const fs::path log = dir_ / "complete.lcm";
  { std::ofstream(log, std::ios::binary) << std::string(5000, 'c'); }
  const pid_t logger = SpawnWithFileSizeLimit(
      {SAMARA_CLI_PATH, "log", "--out", log.string(), "--url", url, "--status-s", "0", "--force"},
      100'000, (dir_ / "log_out.txt").string(), (dir_ / "log_err.txt").string());
  ASSERT_GT(logger, 0);
  auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (ReadText(dir_ / "log_err.txt").find("recording") == std::string::npos &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  bus::LcmBus bus(url);
  ASSERT_TRUE(bus.ok());
  samara::turntable_state_t ts{};
  bool hung = true;
  int code = -1;
  for (int i = 0; i < 200000; ++i) {
    ts.utime = i;
    ASSERT_TRUE(bus.Publish(channels::kTurntableState, ts).ok());
    if (i % 100 == 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      int status = 0;
      if (waitpid(logger, &status, WNOHANG) == logger) {
        hung = false;
        code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        break;
      }
    }
  }
  if (hung) code = WaitPid(logger, 30, &hung);
  const std::string err = ReadText(dir_ / "log_err.txt");
  ASSERT_FALSE(hung) << err;
  EXPECT_EQ(code, cli::kExitBadInput) << err;
  EXPECT_NE(err.find("File too large"), std::string::npos) << err;
  EXPECT_NE(err.find(log.string() + " was kept as it was"), std::string::npos) << err;
  EXPECT_EQ(ReadText(log), std::string(5000, 'c'));
}

TEST_F(LogCliTest, SigintLeavesAReadableLogAndPrintsTheTable) {
  const std::string url = "udpm://239.255.76.67:7694?ttl=0";
  const fs::path log = dir_ / "run.log";
  const fs::path rig = dir_ / "rig.toml";
  { std::ofstream(rig) << "[rig]\nname = \"bench\"\n"; }
  Child logger({SAMARA_CLI_PATH, "log", "--out", log.string(), "--url", url, "--rig", rig.string(),
                "--flush-ms", "20", "--status-s", "0.2"},
               (dir_ / "log_out.txt").string(), (dir_ / "log_err.txt").string());
  ASSERT_TRUE(logger.started());
  // The log_info event is written before the logger subscribes... and the
  // subscription exists before the status line loop starts; wait for both.
  auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (ReadText(dir_ / "log_err.txt").find("recording") == std::string::npos &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  bus::LcmBus bus(url);
  ASSERT_TRUE(bus.ok());
  for (int i = 0; i < 500; ++i) {
    samara::turntable_state_t ts{i, i, 0.1 * i, 1.0, 1.0, 0};
    ASSERT_TRUE(bus.Publish(channels::kTurntableState, ts).ok());
    if (i % 5 == 0) {
      samara::power_t p{i, i, i / 5, 12.0, 0.5};
      ASSERT_TRUE(bus.Publish(channels::kPower, p).ok());
    }
    if (i % 50 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  logger.Signal(SIGINT);
  EXPECT_EQ(logger.Wait(), 0) << ReadText(dir_ / "log_err.txt");
  const std::string table = ReadText(dir_ / "log_out.txt");
  EXPECT_NE(table.find("SAMARA_TURNTABLE_STATE"), std::string::npos) << table;
  EXPECT_NE(table.find("500"), std::string::npos) << table;
  EXPECT_NE(table.find("SAMARA_POWER"), std::string::npos) << table;
  EXPECT_NE(table.find("rate [Hz]"), std::string::npos) << table;
  EXPECT_EQ(table.find("LCM_SELF_TEST"), std::string::npos) << table;
  EXPECT_NE(ReadText(dir_ / "log_err.txt").find("samara log:"), std::string::npos);

  logio::ReadStats stats;
  EXPECT_EQ(CountEvents(log, channels::kTurntableState, &stats), 500u);
  EXPECT_EQ(stats.corrupt_events, 0u);
  EXPECT_FALSE(stats.truncated_tail);
  EXPECT_EQ(CountEvents(log, channels::kPower, &stats), 100u);
  EXPECT_EQ(CountEvents(log, channels::kLogInfo, &stats), 1u);

  // Export it: one CSV per channel, log_info carries the rig file.
  ASSERT_EQ(Run({"export", log.string(), "--out", (dir_ / "csv").string()}), 0) << Err();
  EXPECT_NE(Out().find("SAMARA_TURNTABLE_STATE  samara.turntable_state_t   500"), std::string::npos)
      << Out();
  EXPECT_NE(Out().find("3 channels, 601 rows"), std::string::npos) << Out();
  const std::string csv = ReadText(dir_ / "csv" / "SAMARA_TURNTABLE_STATE.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "utime,receive_utime,angle_rad,rate_rad_per_s,commanded_rate_rad_per_s,fault_flags");
  const std::string info = ReadText(dir_ / "csv" / "SAMARA_LOG_INFO.csv");
  EXPECT_NE(info.find("name = \"\"bench\"\""), std::string::npos) << info;
  EXPECT_NE(info.find(rig.string()), std::string::npos);
  // Again without --force: refused, nothing overwritten.
  EXPECT_NE(Run({"export", log.string(), "--out", (dir_ / "csv").string()}), 0);
  EXPECT_NE(Err().find("--force"), std::string::npos);
  EXPECT_EQ(Run({"export", log.string(), "--out", (dir_ / "csv").string(), "--force"}), 0);
}

// Waits until `samara log` says it is recording (its subscription exists).
void WaitForRecording(const fs::path& err) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (ReadText(err).find("recording") == std::string::npos &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

TEST_F(LogCliTest, SigtermSighupAndSigquitAlsoStopCleanly) {
  const std::string url = "udpm://239.255.76.67:7698?ttl=0";
  for (int sig : {SIGTERM, SIGHUP, SIGQUIT}) {
    SCOPED_TRACE(strsignal(sig));
    const fs::path log = dir_ / ("term" + std::to_string(sig) + ".log");
    Child logger({SAMARA_CLI_PATH, "log", "--out", log.string(), "--url", url, "--status-s", "0"},
                 (dir_ / "o.txt").string(), (dir_ / "e.txt").string());
    WaitForRecording(dir_ / "e.txt");
    bus::LcmBus bus(url);
    samara::power_t p{1, 2, 3, 12.0, 0.5};
    ASSERT_TRUE(bus.Publish(channels::kPower, p).ok());
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    logger.Signal(sig);
    EXPECT_EQ(logger.Wait(), 0) << ReadText(dir_ / "e.txt");
    EXPECT_NE(ReadText(dir_ / "o.txt").find("total"), std::string::npos);
    logio::ReadStats stats;
    EXPECT_EQ(CountEvents(log, channels::kLogInfo, &stats), 1u);
    EXPECT_EQ(CountEvents(log, channels::kPower, &stats), 1u);
  }
}

TEST_F(LogCliTest, NothingArrivedSaysSoAndLeavesNoFile) {
  const std::string url = "udpm://239.255.76.67:7706?ttl=0";
  const fs::path log = dir_ / "quiet.log";
  for (int attempt = 0; attempt < 2; ++attempt) {  // the retry is not blocked
    Child logger({SAMARA_CLI_PATH, "log", "--out", log.string(), "--url", url, "--status-s", "0"},
                 (dir_ / "o.txt").string(), (dir_ / "e.txt").string());
    WaitForRecording(dir_ / "e.txt");
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    logger.Signal(SIGINT);
    EXPECT_EQ(logger.Wait(), cli::kExitNoData);
    const std::vector<std::string> lines = testing::Lines(ReadText(dir_ / "e.txt"));
    ASSERT_EQ(lines.size(), 2u) << ReadText(dir_ / "e.txt");  // "recording ..." and the verdict
    EXPECT_EQ(lines[1].rfind("samara: nothing arrived on " + url + " in ", 0), 0u) << lines[1];
    EXPECT_NE(
        lines[1].find(" s (channels '.*'); no log written (" + log.string() + " not created)"),
        std::string::npos)
        << lines[1];
    EXPECT_FALSE(fs::exists(log));
  }
  // With --force over an existing log, the old one stays as it was.
  {
    std::ofstream(log) << "last week's log";
  }
  Child logger(
      {SAMARA_CLI_PATH, "log", "--out", log.string(), "--url", url, "--status-s", "0", "--force"},
      (dir_ / "o.txt").string(), (dir_ / "e.txt").string());
  WaitForRecording(dir_ / "e.txt");
  logger.Signal(SIGINT);
  EXPECT_EQ(logger.Wait(), cli::kExitNoData);
  EXPECT_NE(ReadText(dir_ / "e.txt").find(log.string() + " left as it was"), std::string::npos);
  EXPECT_EQ(ReadText(log), "last week's log");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 3);  // + o, e
}

TEST_F(LogCliTest, AFailedStartLeavesNoStub) {
  const fs::path log = dir_ / "retry.log";
  const std::string url = "udpm://239.255.76.67:7707?ttl=0";
  EXPECT_EQ(Run({"log", "--out", log.string(), "--url", url, "--channel", "["}),
            cli::kExitBadInput);
  ASSERT_EQ(testing::Lines(Err()).size(), 1u) << Err();
  EXPECT_EQ(Err().rfind("samara: --channel '[' is not a valid regular expression: ", 0), 0u)
      << Err();
  EXPECT_FALSE(fs::exists(log));
  EXPECT_EQ(Run({"log", "--out", log.string(), "--url", "udpm://999.1.1.1:7667"}),
            cli::kExitBadInput);
  ASSERT_EQ(testing::Lines(Err()).size(), 1u) << Err();
  EXPECT_NE(Err().find("999.1.1.1"), std::string::npos) << Err();
  EXPECT_FALSE(fs::exists(log));
  // The retry with a good URL and regex starts.
  Child logger({SAMARA_CLI_PATH, "log", "--out", log.string(), "--url", url, "--status-s", "0"},
               (dir_ / "o.txt").string(), (dir_ / "e.txt").string());
  WaitForRecording(dir_ / "e.txt");
  bus::LcmBus bus(url);
  samara::power_t p{1, 2, 3, 12.0, 0.5};
  ASSERT_TRUE(bus.Publish(channels::kPower, p).ok());
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  logger.Signal(SIGINT);
  EXPECT_EQ(logger.Wait(), 0) << ReadText(dir_ / "e.txt");
  logio::ReadStats stats;
  EXPECT_EQ(CountEvents(log, channels::kPower, &stats), 1u);
  // The log is never written over its own rig file.
  const fs::path rig = dir_ / "rig.toml";
  {
    std::ofstream(rig) << "[rig]\nname = \"bench\"\n";
  }
  EXPECT_EQ(Run({"log", "--out", rig.string(), "--rig", rig.string(), "--force"}),
            cli::kExitBadInput);
  EXPECT_NE(Err().find("is the same file as the input"), std::string::npos) << Err();
  EXPECT_EQ(ReadText(rig), "[rig]\nname = \"bench\"\n");
}

TEST_F(LogCliTest, RatesAreOnTheRigClockOfASimulatedBench) {
  // sim_wing's load cell samples at 1 kHz of its clock; at --time-scale 20
  // it publishes 20 000 messages per wall second.
  const std::string url = "udpm://239.255.76.67:7708?ttl=0";
  const fs::path log = dir_ / "sim.log";
  Child logger({SAMARA_CLI_PATH, "log", "--out", log.string(), "--url", url, "--status-s", "0"},
               (dir_ / "o.txt").string(), (dir_ / "e.txt").string());
  WaitForRecording(dir_ / "e.txt");
  EXPECT_EQ(Run({"drive", std::string(SAMARA_DATASETS_DIR) + "/rigs/sim_wing.toml", "--url", url,
                 "--time-scale", "20", "--duration", "10", "--quiet"}),
            0)
      << Err();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  logger.Signal(SIGINT);
  ASSERT_EQ(logger.Wait(), 0) << ReadText(dir_ / "e.txt");
  const std::string table = ReadText(dir_ / "o.txt");
  std::string ft_line;
  for (const std::string& line : testing::Lines(table)) {
    if (line.rfind(channels::kForceTorque, 0) == 0 &&
        line[std::strlen(channels::kForceTorque)] == ' ') {
      ft_line = line;
    }
  }
  ASSERT_FALSE(ft_line.empty()) << table;
  std::istringstream fields(ft_line);
  std::string channel, clock;
  uint64_t messages = 0;
  double rate = 0;
  fields >> channel >> messages >> rate >> clock;
  EXPECT_NEAR(rate, 1000.0, 5.0) << table;
  EXPECT_EQ(clock, "rig") << table;
  EXPECT_GT(messages, 9000u) << table;
}

TEST_F(LogCliTest, ClearErrors) {
  const fs::path existing = dir_ / "existing.log";
  { std::ofstream(existing) << "keep me"; }
  EXPECT_NE(Run({"log", "--out", existing.string(), "--url", "udpm://239.255.76.67:7699?ttl=0"}), 0);
  EXPECT_NE(Err().find("exists; pass --force"), std::string::npos) << Err();
  EXPECT_EQ(ReadText(existing), "keep me");

  EXPECT_NE(Run({"log", "--out", (dir_ / "no" / "dir.log").string(), "--url",
                 "udpm://239.255.76.67:7699?ttl=0"}), 0);
  EXPECT_NE(Err().find("directory does not exist"), std::string::npos) << Err();

  {
    // A full disk: a file-size limit smaller than the log's header, which
    // the child inherits (with SIGXFSZ ignored, a write past it fails). Not
    // /dev/full: a regression would rename a file over the machine's device.
    std::signal(SIGXFSZ, SIG_IGN);
    rlimit old{};
    ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &old), 0);
    rlimit small = old;
    small.rlim_cur = 150;
    ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &small), 0);
    const int rc = Run(
        {"log", "--out", (dir_ / "full.log").string(), "--url", "udpm://239.255.76.67:7699?ttl=0"});
    ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &old), 0);
    std::signal(SIGXFSZ, SIG_DFL);
    EXPECT_EQ(rc, cli::kExitBadInput);
    EXPECT_NE(Err().find("write failed"), std::string::npos) << Err();
    EXPECT_FALSE(fs::exists(dir_ / "full.log")) << "a failed start leaves no stub";
  }

  EXPECT_NE(Run({"log", "--out", (dir_ / "x.log").string(), "--rig", (dir_ / "nope.toml").string()}), 0);
  EXPECT_NE(Err().find("cannot read the rig file"), std::string::npos) << Err();

  { std::ofstream(dir_ / "garbage.log") << "this is not a log at all\n"; }
  EXPECT_NE(Run({"export", (dir_ / "garbage.log").string(), "--out", (dir_ / "o").string()}), 0);
  EXPECT_NE(Err().find("garbage.log: not an LCM event log"), std::string::npos) << Err();
  EXPECT_NE(Run({"export", (dir_ / "missing.log").string(), "--out", (dir_ / "o").string()}), 0);
  EXPECT_NE(Err().find("missing.log"), std::string::npos) << Err();
  EXPECT_NE(Run({"export", dir_.string(), "--out", (dir_ / "o").string()}), 0);
  EXPECT_NE(Err().find("is a directory"), std::string::npos) << Err();

  EXPECT_EQ(Run({"log", "--help"}), 0);
  EXPECT_NE(Out().find("--flush-ms"), std::string::npos);
  EXPECT_EQ(Run({"export", "--help"}), 0);
  EXPECT_NE(Out().find("--out"), std::string::npos);
}

}  // namespace
}  // namespace samara
