// `samara drive` as the operator runs it: a subprocess on host-only
// multicast, stopped by SIGINT or SIGTERM while the turntable moves, must
// leave the turntable commanded to zero and the supply off, and exit 0.
// Bad rig files are refused before anything moves.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include "lcmtypes/channels.h"
#include "samara/device_status_t.hpp"
#include "samara/run_marker_t.hpp"
#include "samara/supply_state_t.hpp"
#include "samara/turntable_state_t.hpp"

namespace {

struct Child {
  pid_t pid = -1;
  std::string stderr_path;
};

Child Spawn(const std::vector<std::string>& args, const std::string& stderr_path) {
  Child c;
  c.stderr_path = stderr_path;
  c.pid = fork();
  if (c.pid == 0) {
    int fd = open(stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, 2);
      dup2(fd, 1);
    }
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return c;
}

// Waits up to timeout for the child; returns its exit status or -1.
int WaitExit(pid_t pid, std::chrono::seconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    int status = 0;
    pid_t r = waitpid(pid, &status, WNOHANG);
    if (r == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  return -1;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string TempDir() {
  char tmpl[] = "/tmp/samara_drive_test_XXXXXX";
  const char* d = mkdtemp(tmpl);
  return d != nullptr ? d : "/tmp";
}

template <typename T>
struct MsgOf;
template <typename C, typename M>
struct MsgOf<void (C::*)(const lcm::ReceiveBuffer*, const std::string&, const M*)> {
  using type = M;
};

struct Listener {
  // Member handlers through subscribeFunction: LCM's member-method
  // subscribe() trips UBSan in lcm-cpp-impl.hpp under the sanitizer build.
  template <auto Method>
  static void Thunk(const lcm::ReceiveBuffer* rb, const std::string& ch,
                    const typename MsgOf<decltype(Method)>::type* m, Listener* self) {
    (self->*Method)(rb, ch, m);
  }
  lcm::LCM lcm;
  std::mutex mu;
  std::vector<samara::turntable_state_t> turntable;
  std::vector<samara::supply_state_t> supply;
  std::vector<samara::device_status_t> status;
  std::atomic<bool> done{false};
  std::thread thread;

  explicit Listener(const std::string& url) : lcm(url) {
    lcm.subscribeFunction(samara::channels::kTurntableState, &Thunk<&Listener::Tt>, this)->setQueueCapacity(100000);
    lcm.subscribeFunction(samara::channels::kSupplyState, &Thunk<&Listener::Sup>, this)->setQueueCapacity(100000);
    lcm.subscribeFunction(samara::channels::kDeviceStatus, &Thunk<&Listener::Stat>, this)->setQueueCapacity(100000);
    thread = std::thread([this] {
      while (!done) lcm.handleTimeout(20);
      while (lcm.handleTimeout(100) > 0) {
      }
    });
  }
  void Finish() {
    done = true;
    if (thread.joinable()) thread.join();
  }
  ~Listener() { Finish(); }
  void Tt(const lcm::ReceiveBuffer*, const std::string&, const samara::turntable_state_t* m) {
    std::lock_guard<std::mutex> l(mu);
    turntable.push_back(*m);
  }
  void Sup(const lcm::ReceiveBuffer*, const std::string&, const samara::supply_state_t* m) {
    std::lock_guard<std::mutex> l(mu);
    supply.push_back(*m);
  }
  void Stat(const lcm::ReceiveBuffer*, const std::string&, const samara::device_status_t* m) {
    std::lock_guard<std::mutex> l(mu);
    status.push_back(*m);
  }
  double LastRate() {
    std::lock_guard<std::mutex> l(mu);
    return turntable.empty() ? 0.0 : turntable.back().rate_rad_per_s;
  }
};

void StopWhileMovingLeavesTheRigSafe(int signal_number, const std::string& url) {
  Listener listener(url);
  ASSERT_TRUE(listener.lcm.good());
  const std::string dir = TempDir();
  Child c = Spawn({SAMARA_CLI_PATH, "drive", std::string(SAMARA_DATASETS_DIR) + "/rigs/sim_wing.toml", "--url", url,
                   "--time-scale", "5"},
                  dir + "/out.txt");
  ASSERT_GT(c.pid, 0);
  // The schedule rests 5 s (1 s wall at 5x), then spins up to 2π rad/s.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (listener.LastRate() < 3.0 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_GE(listener.LastRate(), 3.0) << "the turntable never moved: " << ReadFile(c.stderr_path);
  kill(c.pid, signal_number);
  const int code = WaitExit(c.pid, std::chrono::seconds(30));
  listener.Finish();
  const std::string out = ReadFile(c.stderr_path);
  EXPECT_EQ(code, 0) << out;
  EXPECT_NE(out.find("ramping the turntable to zero, supply off"), std::string::npos) << out;
  std::lock_guard<std::mutex> l(listener.mu);
  ASSERT_FALSE(listener.turntable.empty());
  const samara::turntable_state_t& last = listener.turntable.back();
  EXPECT_EQ(last.commanded_rate_rad_per_s, 0.0);
  EXPECT_LT(std::abs(last.rate_rad_per_s), 0.1);
  // Ramped, not dropped: intermediate commanded rates between the
  // setpoint and zero were on the wire after the signal.
  int ramp_states = 0;
  for (const auto& s : listener.turntable) {
    if (s.commanded_rate_rad_per_s > 0.5 && s.commanded_rate_rad_per_s < 5.5) ++ramp_states;
  }
  EXPECT_GE(ramp_states, 2);
  ASSERT_FALSE(listener.supply.empty());
  EXPECT_FALSE(listener.supply.back().output_on);
  ASSERT_FALSE(listener.status.empty());
  EXPECT_NE(listener.status.back().lifecycle_state, 2);  // stopped, not left active
  std::filesystem::remove_all(dir);
}

TEST(DriveCli, SigintWhileMovingRampsToZeroSupplyOffExit0) {
  StopWhileMovingLeavesTheRigSafe(SIGINT, "udpm://239.255.76.67:7663?ttl=0");
}

TEST(DriveCli, SigtermWhileMovingRampsToZeroSupplyOffExit0) {
  StopWhileMovingLeavesTheRigSafe(SIGTERM, "udpm://239.255.76.67:7664?ttl=0");
}

// Runs `samara drive` on a rig text and returns (exit code, output).
std::pair<int, std::string> DriveRig(const std::string& text, const std::vector<std::string>& extra = {}) {
  const std::string dir = TempDir();
  const std::string rig = dir + "/rig.toml";
  std::ofstream(rig) << text;
  std::vector<std::string> args = {SAMARA_CLI_PATH, "drive", rig, "--url", "memq://"};
  args.insert(args.end(), extra.begin(), extra.end());
  Child c = Spawn(args, dir + "/out.txt");
  const int code = WaitExit(c.pid, std::chrono::seconds(30));
  std::string out = ReadFile(dir + "/out.txt");
  std::filesystem::remove_all(dir);
  return {code, out};
}

std::string SimWingText() { return ReadFile(std::string(SAMARA_DATASETS_DIR) + "/rigs/sim_wing.toml"); }

TEST(DriveCli, UnknownUriSchemeIsAClearError) {
  std::string t = SimWingText();
  t.replace(t.find("uri = \"sim://\""), 14, "uri = \"warp://x\"");
  auto [code, out] = DriveRig(t);
  EXPECT_NE(code, 0);
  EXPECT_NE(out.find("samara: "), std::string::npos) << out;
  EXPECT_NE(out.find("rig.toml:23:7: devices.load_cell.uri: unknown URI scheme 'warp://'"), std::string::npos) << out;
  EXPECT_EQ(out.find("running"), std::string::npos) << out;
}

TEST(DriveCli, MissingDeviceKindIsAClearError) {
  std::string t = SimWingText();
  t.replace(t.find("kind = \"turntable\""), 18, "");
  auto [code, out] = DriveRig(t);
  EXPECT_NE(code, 0);
  EXPECT_NE(out.find("[devices.turntable]: missing key 'kind'"), std::string::npos) << out;
}

TEST(DriveCli, ScheduleOverALimitIsRefusedBeforeAnythingMoves) {
  std::string t = SimWingText();
  t.replace(t.find("rate_rad_per_s = 43.982"), 23, "rate_rad_per_s = 60.0");
  auto [code, out] = DriveRig(t);
  EXPECT_NE(code, 0);
  EXPECT_NE(out.find("experiment.steps[4].rate_rad_per_s: 60 rad/s exceeds limits.max_turntable_rate_rad_per_s"),
            std::string::npos)
      << out;
  EXPECT_EQ(out.find("running"), std::string::npos) << out;
}

TEST(DriveCli, RunsAnUnattendedScheduleToTheEnd) {
  std::string t = SimWingText();
  auto [code, out] = DriveRig(t, {"--time-scale", "0"});
  EXPECT_EQ(code, 0) << out;
  EXPECT_NE(out.find("experiment done"), std::string::npos) << out;
  EXPECT_NE(out.find("experiment complete"), std::string::npos) << out;
}

TEST(DriveCli, HelpAndBadOptions) {
  auto [code, out] = DriveRig(SimWingText(), {"--help"});
  EXPECT_EQ(code, 0);
  EXPECT_NE(out.find("--time-scale"), std::string::npos) << out;
  EXPECT_NE(out.find("--duration"), std::string::npos) << out;
  auto [code2, out2] = DriveRig(SimWingText(), {"--time-scale", "-1"});
  EXPECT_NE(code2, 0);
  EXPECT_NE(out2.find("time scale must be >= 0"), std::string::npos) << out2;
}

}  // namespace
