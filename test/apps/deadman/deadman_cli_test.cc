// `samara drive`, `run` and `hil` with their supply on the GPD-3303S
// emulator (the rest of the rig simulated), judged by the emulator's own
// output state:
// - SIGKILL mid-step with the supply on: the output is off within 1 s (the
//   dead-man supervisor);
// - SIGTSTP (Ctrl-Z), SIGTTIN and SIGTTOU are stop requests: safe stop,
//   exit 128 + the signal;
// - a supply whose output ignores OUT0, or that stops answering, is never
//   called safe: one UNSAFE line naming it, exit kExitUnsafe (6).
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "test/emulators/gpd3303/gpd3303_emulator.h"

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using samara::emulators::Gpd3303Emulator;
using samara::emulators::Gpd3303Fault;

constexpr int kExitUnsafe = 6;  // apps/samara/exit_codes.h

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool WaitFor(const std::function<bool()>& done, std::chrono::milliseconds timeout) {
  const auto end = Clock::now() + timeout;
  while (!done()) {
    if (Clock::now() >= end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

// A shipped rig with its [devices.supply] table replaced by the emulator's.
std::string RigWithEmulatedSupply(const std::string& shipped, const std::string& pty) {
  std::string text = Slurp(std::string(SAMARA_DATASETS_DIR) + "/rigs/" + shipped);
  const size_t begin = text.find("[devices.supply]");
  EXPECT_NE(begin, std::string::npos);
  const size_t end = text.find("\n[", begin);
  text.replace(begin, end - begin + 1,
               "[devices.supply]\nkind = \"supply\"\nuri = \"gpd3303://" + pty +
                   "\"\npublish_rate_Hz = 5\nreply_timeout_s = 0.5\n\n");
  // The GPD-3303S's range on one channel.
  for (const std::string key : {"max_supply_current_A = ", "current_limit_A = "}) {
    for (size_t at = text.find(key); at != std::string::npos; at = text.find(key, at + 1)) {
      const size_t eol = text.find('\n', at);
      text.replace(at, eol - at, key + "3.0");
    }
  }
  return text;
}

// Long settle and measure windows: the signal always lands mid-step.
const char kRunPlan[] = R"([campaign]
name = "deadman_run"
[settle]
mode = "fixed"
[[configs]]
kind = "prop"
config = "driven"
rate_rad_per_s = 2.0
voltages_V = [2.0]
rest_s = 0.5
settle_s = 60.0
measure_s = 60.0
)";

const char kHilPlan[] = R"([campaign]
name = "deadman_hil"
r_m = 0.247
[hil]
mass_kg = 0.034
hover_rate_rad_per_s = 18.8
hover_voltage_V = 2.53
[settle]
mode = "fixed"
[[configs]]
kind = "hil"
config = "hover"
rates_rad_per_s = [18.8]
voltage_V = 2.53
rest_s = 0.5
settle_s = 60.0
measure_s = 60.0
)";

const char kDriveExperiment[] = R"(
[experiment]
config = "deadman"
rest_s = 0.5
end_rest_s = 0.5
current_limit_A = 1.0

[[experiment.steps]]
rate_rad_per_s = 2.0
voltage_V = 2.0
settle_s = 60.0
measure_s = 60.0
)";

struct Ending {
  bool exited = false;
  int code = -1;
  int signal = 0;
};

class DeadmanCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto e = Gpd3303Emulator::Start({});
    ASSERT_TRUE(e.ok()) << e.status().ToString();
    emulator_ = std::move(*e);
    char tmpl[] = "/tmp/samara_deadman_cli_XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override {
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
    fs::remove_all(dir_);
  }

  std::string Write(const std::string& name, const std::string& text) {
    const std::string path = (fs::path(dir_) / name).string();
    std::ofstream(path) << text;
    return path;
  }

  // drive: sim_hil's bench with the emulated supply and a powered step.
  // Each test its own port: two rigs on one URL are refused.
  std::vector<std::string> Drive(int port) {
    std::string rig = RigWithEmulatedSupply("sim_hil.toml", emulator_->path());
    const size_t experiment = rig.find("\n[experiment]");
    if (experiment != std::string::npos) rig.resize(experiment + 1);
    const std::string path = Write("rig.toml", rig + kDriveExperiment);
    return {SAMARA_CLI_PATH, "drive", path, "--url",
            "udpm://239.255.76.67:" + std::to_string(port) + "?ttl=0", "--quiet"};
  }
  std::vector<std::string> Run() {
    const std::string rig = Write("rig.toml", RigWithEmulatedSupply("sim_prop.toml", emulator_->path()));
    return {SAMARA_CLI_PATH, "run", Write("plan.toml", kRunPlan), "--rig", rig,
            "--out", (fs::path(dir_) / "out").string(), "--yes"};
  }
  std::vector<std::string> Hil() {
    const std::string rig = Write("rig.toml", RigWithEmulatedSupply("sim_hil.toml", emulator_->path()));
    return {SAMARA_CLI_PATH, "hil", Write("plan.toml", kHilPlan), "--rig", rig,
            "--out", (fs::path(dir_) / "out").string(), "--yes"};
  }

  void Spawn(const std::vector<std::string>& args) {
    out_ = (fs::path(dir_) / "out.txt").string();
    pid_ = fork();
    if (pid_ == 0) {
      const int fd = open(out_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      dup2(fd, 1);
      dup2(fd, 2);
      for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGPIPE, SIGTSTP, SIGTTIN, SIGTTOU}) signal(sig, SIG_DFL);
      sigset_t none;
      sigemptyset(&none);
      sigprocmask(SIG_SETMASK, &none, nullptr);
      std::vector<char*> argv;
      for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      execv(argv[0], argv.data());
      _exit(127);
    }
    ASSERT_GT(pid_, 0);
  }

  // The emulator's output on at the step's voltage.
  void WaitForOutputOn(double voltage_V) {
    int status = 0;
    ASSERT_TRUE(WaitFor([&] { return emulator_->output_on() || waitpid(pid_, &status, WNOHANG) == pid_; },
                        std::chrono::seconds(60)));
    ASSERT_TRUE(emulator_->output_on()) << "the output never came on: " << Slurp(out_);
    EXPECT_NEAR(emulator_->set_voltage_V(1), voltage_V, 1e-9);
    // Mid-step: the supply worker is polling the line.
    std::this_thread::sleep_for(std::chrono::milliseconds(700));
    ASSERT_TRUE(emulator_->output_on());
  }

  // A job-control signal mid-step is a stop request: the safe stop, exit
  // 128 + the signal, the supply off. Returns the command's output.
  std::string StopMidStepAndExpectSafe(const std::vector<std::string>& args, double voltage_V,
                                       int signal_number, const std::string& stop_line) {
    Spawn(args);
    WaitForOutputOn(voltage_V);
    EXPECT_EQ(kill(pid_, signal_number), 0);
    const Ending e = WaitEnd(std::chrono::seconds(60));
    const std::string out = Slurp(out_);
    EXPECT_TRUE(e.exited && e.code == 128 + signal_number)
        << "exit " << e.code << " signal " << e.signal << "\n" << out;
    EXPECT_NE(out.find(stop_line), std::string::npos) << out;
    EXPECT_FALSE(emulator_->output_on());
    return out;
  }

  Ending WaitEnd(std::chrono::seconds timeout) {
    Ending e;
    int status = 0;
    const bool ended = WaitFor([&] { return waitpid(pid_, &status, WNOHANG) == pid_; }, timeout);
    EXPECT_TRUE(ended) << "still running";
    if (!ended) return e;
    pid_ = -1;
    e.exited = WIFEXITED(status);
    e.code = e.exited ? WEXITSTATUS(status) : -1;
    e.signal = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
    return e;
  }

  // SIGKILL mid-step: the emulator's output off within 1 s.
  void KillMidStepAndExpectOffWithinOneSecond(const std::vector<std::string>& args, double voltage_V) {
    Spawn(args);
    WaitForOutputOn(voltage_V);
    ASSERT_EQ(kill(pid_, SIGKILL), 0);
    const auto killed = Clock::now();
    ASSERT_TRUE(WaitFor([&] { return !emulator_->output_on(); }, std::chrono::seconds(5)))
        << "the output is still on 5 s after SIGKILL: " << Slurp(out_);
    const auto took = std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - killed);
    std::printf("%s: output off %lld ms after SIGKILL\n", args[1].c_str(), static_cast<long long>(took.count()));
    EXPECT_LT(took.count(), 1000);
    const Ending e = WaitEnd(std::chrono::seconds(10));
    EXPECT_EQ(e.signal, SIGKILL);
    // The supervisor says what it did, on the process's stderr.
    EXPECT_TRUE(WaitFor([&] { return Slurp(out_).find("STATUS? reads the output off") != std::string::npos; },
                        std::chrono::seconds(10)))
        << Slurp(out_);
  }

  std::unique_ptr<Gpd3303Emulator> emulator_;
  std::string dir_, out_;
  pid_t pid_ = -1;
};

TEST_F(DeadmanCliTest, DriveSigkilledMidStepSupplyOffWithinOneSecond) {
  KillMidStepAndExpectOffWithinOneSecond(Drive(7791), 2.0);
}

TEST_F(DeadmanCliTest, RunSigkilledMidStepSupplyOffWithinOneSecond) {
  KillMidStepAndExpectOffWithinOneSecond(Run(), 2.0);
}

TEST_F(DeadmanCliTest, HilSigkilledMidStepSupplyOffWithinOneSecond) {
  KillMidStepAndExpectOffWithinOneSecond(Hil(), 2.53);
}

TEST_F(DeadmanCliTest, DriveSigtstpIsAStopRequestExit148SupplyOff) {
  const std::string out =
      StopMidStepAndExpectSafe(Drive(7792), 2.0, SIGTSTP, "samara: stopped by SIGTSTP");
  EXPECT_NE(out.find("the rig was left safe"), std::string::npos) << out;
  EXPECT_EQ(out.find("UNSAFE"), std::string::npos) << out;
  // Its own stop switched it off: the supervisor had nothing to do.
  EXPECT_EQ(out.find("samara dead-man"), std::string::npos) << out;
}

TEST_F(DeadmanCliTest, RunSigttouIsAStopRequestExit150SupplyOff) {
  StopMidStepAndExpectSafe(Run(), 2.0, SIGTTOU, "stopped by SIGTTOU");
}

TEST_F(DeadmanCliTest, HilSigttinIsAStopRequestExit149SupplyOff) {
  StopMidStepAndExpectSafe(Hil(), 2.53, SIGTTIN, "stopped by SIGTTIN");
}

TEST_F(DeadmanCliTest, DriveOutputThatIgnoresOut0IsUnsafeExit6) {
  Spawn(Drive(7793));
  WaitForOutputOn(2.0);
  emulator_->InjectFault(Gpd3303Fault::kIgnoresOutputOff);
  ASSERT_EQ(kill(pid_, SIGINT), 0);
  const Ending e = WaitEnd(std::chrono::seconds(60));
  const std::string out = Slurp(out_);
  EXPECT_TRUE(e.exited && e.code == kExitUnsafe) << "exit " << e.code << " signal " << e.signal << "\n" << out;
  EXPECT_NE(out.find("samara: UNSAFE: could not confirm 'supply' (gpd3303://" + emulator_->path() + ") is off"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("Switch it off by hand."), std::string::npos) << out;
  EXPECT_EQ(out.find("left safe"), std::string::npos) << out;
  EXPECT_TRUE(emulator_->output_on());  // it really is still on
  // The supervisor, still armed, tried again when the process ended.
  EXPECT_TRUE(WaitFor([&] { return Slurp(out_).find("SWITCH IT OFF BY HAND") != std::string::npos; },
                      std::chrono::seconds(10)))
      << Slurp(out_);
}

TEST_F(DeadmanCliTest, DriveSupplyThatStopsAnsweringIsUnsafeExit6) {
  Spawn(Drive(7794));
  WaitForOutputOn(2.0);
  emulator_->InjectFault(Gpd3303Fault::kSilent);
  const Ending e = WaitEnd(std::chrono::seconds(60));
  const std::string out = Slurp(out_);
  EXPECT_TRUE(e.exited && e.code == kExitUnsafe) << "exit " << e.code << " signal " << e.signal << "\n" << out;
  EXPECT_NE(out.find("samara: UNSAFE: could not confirm 'supply'"), std::string::npos) << out;
  EXPECT_EQ(out.find("left safe"), std::string::npos) << out;
}

TEST_F(DeadmanCliTest, RunOutputThatIgnoresOut0IsUnsafeExit6) {
  Spawn(Run());
  WaitForOutputOn(2.0);
  emulator_->InjectFault(Gpd3303Fault::kIgnoresOutputOff);
  ASSERT_EQ(kill(pid_, SIGINT), 0);
  const Ending e = WaitEnd(std::chrono::seconds(60));
  const std::string out = Slurp(out_);
  EXPECT_TRUE(e.exited && e.code == kExitUnsafe) << "exit " << e.code << " signal " << e.signal << "\n" << out;
  EXPECT_NE(out.find("samara: UNSAFE: could not confirm 'supply'"), std::string::npos) << out;
  EXPECT_EQ(out.find("the rig was left safe"), std::string::npos) << out;
}

}  // namespace
