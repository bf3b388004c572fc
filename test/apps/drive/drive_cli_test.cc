// `samara drive` as the operator runs it: a subprocess on host-only
// multicast. Every way of ending it mid-step — SIGINT, SIGTERM, SIGHUP,
// SIGQUIT, a second signal during the stop, the reader of its output going
// away — leaves the supply off and the turntable commanded to zero, and
// exits with the status of exit_codes.h. A second rig on a busy URL is
// refused. Bad rig files are refused before anything moves.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <lcm/lcm-cpp.hpp>
#include <mutex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "lcmtypes/channels.h"
#include "samara/device_status_t.hpp"
#include "samara/run_marker_t.hpp"
#include "samara/session_info_t.hpp"
#include "samara/supply_state_t.hpp"
#include "samara/turntable_command_t.hpp"
#include "samara/turntable_state_t.hpp"
#include "test/emulators/gpd3303/gpd3303_emulator.h"

namespace {

using Clock = std::chrono::steady_clock;

std::string Url(int port) { return "udpm://239.255.76.67:" + std::to_string(port) + "?ttl=0"; }
std::string RigPath(const std::string& name) { return std::string(SAMARA_DATASETS_DIR) + "/rigs/" + name; }

struct SpawnOptions {
  int stdout_fd = -1;  // -1: the output file
  int stderr_fd = -1;
  bool ignore_hup = false;  // as nohup starts it
};

struct Child {
  pid_t pid = -1;
  std::string out_path;
};

// Starts the CLI with stdout and stderr to out_path unless fds are given.
// The signal dispositions it starts with are the defaults (a test runner
// may ignore some), except SIGHUP under ignore_hup.
Child Spawn(const std::vector<std::string>& args, const std::string& out_path, SpawnOptions o = {}) {
  Child c;
  c.out_path = out_path;
  c.pid = fork();
  if (c.pid == 0) {
    int fd = open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(o.stdout_fd >= 0 ? o.stdout_fd : fd, 1);
    dup2(o.stderr_fd >= 0 ? o.stderr_fd : fd, 2);
    for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGPIPE}) signal(sig, SIG_DFL);
    if (o.ignore_hup) signal(SIGHUP, SIG_IGN);
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return c;
}

// How a child ended: an exit status is not a death by signal.
struct Ending {
  bool exited = false;
  int code = -1;     // when exited
  int signal = 0;    // when killed by a signal
  bool timed_out = false;
};
std::ostream& operator<<(std::ostream& os, const Ending& e) {
  if (e.timed_out) return os << "still running (killed by the test)";
  if (e.exited) return os << "exit " << e.code;
  return os << "killed by signal " << e.signal;
}

Ending WaitEnd(pid_t pid, std::chrono::seconds timeout) {
  const auto end = Clock::now() + timeout;
  Ending e;
  while (Clock::now() < end) {
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) {
      e.exited = WIFEXITED(status);
      e.code = e.exited ? WEXITSTATUS(status) : -1;
      e.signal = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
      return e;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  e.timed_out = true;
  return e;
}

bool Running(pid_t pid) {
  int status = 0;
  return waitpid(pid, &status, WNOHANG) == 0;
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

std::string HostName() {
  char host[256] = {};
  gethostname(host, sizeof host - 1);
  return host;
}

template <typename T>
struct MsgOf;
template <typename C, typename M>
struct MsgOf<void (C::*)(const lcm::ReceiveBuffer*, const std::string&, const M*)> {
  using type = M;
};

// What the rig published, as another process on the URL hears it.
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
  std::vector<samara::session_info_t> sessions;
  std::vector<samara::run_marker_t> markers;
  std::atomic<bool> done{false};
  std::thread thread;

  // A 4 MB receive buffer (the kernel caps it at net.core.rmem_max): the
  // sanitizer build drains slower than the 10x HIL rig publishes, and a
  // full default buffer (208 KB) drops the last datagrams, the safe states.
  explicit Listener(const std::string& url) : lcm(url + "&recv_buf_size=4194304") {
    lcm.subscribeFunction(samara::channels::kTurntableState, &Thunk<&Listener::Tt>, this)->setQueueCapacity(100000);
    lcm.subscribeFunction(samara::channels::kSupplyState, &Thunk<&Listener::Sup>, this)->setQueueCapacity(100000);
    lcm.subscribeFunction(samara::channels::kDeviceStatus, &Thunk<&Listener::Stat>, this)->setQueueCapacity(100000);
    lcm.subscribeFunction(samara::channels::kSession, &Thunk<&Listener::Sess>, this)->setQueueCapacity(100000);
    lcm.subscribeFunction(samara::channels::kRunMarker, &Thunk<&Listener::Mark>, this)->setQueueCapacity(100000);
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
  void Sess(const lcm::ReceiveBuffer*, const std::string&, const samara::session_info_t* m) {
    std::lock_guard<std::mutex> l(mu);
    sessions.push_back(*m);
  }
  void Mark(const lcm::ReceiveBuffer*, const std::string&, const samara::run_marker_t* m) {
    std::lock_guard<std::mutex> l(mu);
    markers.push_back(*m);
  }
  // sim_hil mid-step: the turntable at 18.8 rad/s and the supply on at 2.53 V.
  bool MidStep() {
    std::lock_guard<std::mutex> l(mu);
    if (turntable.empty() || turntable.back().rate_rad_per_s < 18.5) return false;
    for (auto it = supply.rbegin(); it != supply.rend(); ++it) {
      if (it->channel == 1) return it->output_on && std::abs(it->set_voltage_V - 2.53) < 1e-9;
    }
    return false;
  }
  bool Moving() {
    std::lock_guard<std::mutex> l(mu);
    return !turntable.empty() && turntable.back().rate_rad_per_s > 1.0;
  }
  bool WaitFor(bool (Listener::*cond)(), std::chrono::seconds timeout) {
    const auto end = Clock::now() + timeout;
    while (!(this->*cond)() && Clock::now() < end) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    return (this->*cond)();
  }
  std::set<int64_t> SessionIds() {
    std::lock_guard<std::mutex> l(mu);
    std::set<int64_t> ids;
    for (const auto& s : sessions) ids.insert(s.session_id);
    return ids;
  }
};

// The last word on the bus is the safe state: every supply channel's last
// state off, the turntable's last state commanded to zero and at rest.
void ExpectSafeFinalStates(Listener& listener) {
  std::lock_guard<std::mutex> l(listener.mu);
  ASSERT_FALSE(listener.turntable.empty());
  const samara::turntable_state_t& last = listener.turntable.back();
  EXPECT_EQ(last.commanded_rate_rad_per_s, 0.0);
  EXPECT_LT(std::abs(last.rate_rad_per_s), 0.1);
  bool seen[3] = {false, false, false};
  for (auto it = listener.supply.rbegin(); it != listener.supply.rend(); ++it) {
    if (it->channel < 1 || it->channel > 2 || seen[it->channel]) continue;
    seen[it->channel] = true;
    EXPECT_FALSE(it->output_on) << "channel " << int(it->channel);
  }
  EXPECT_TRUE(seen[1]);
  ASSERT_FALSE(listener.status.empty());
  EXPECT_NE(listener.status.back().lifecycle_state, 2);  // stopped, not left active
}

// Commanded rates between the setpoint and zero were on the wire after
// `since_utime`: ramped down, not dropped.
int RampStates(Listener& listener, double from_rad_per_s) {
  std::lock_guard<std::mutex> l(listener.mu);
  int n = 0;
  bool after_peak = false;
  for (const auto& s : listener.turntable) {
    after_peak = after_peak || s.commanded_rate_rad_per_s >= from_rad_per_s - 0.01;
    if (after_peak && s.commanded_rate_rad_per_s > 0.5 && s.commanded_rate_rad_per_s < from_rad_per_s - 1.0) ++n;
  }
  return n;
}

std::vector<std::string> DriveHil(const std::string& url, std::vector<std::string> extra = {}) {
  std::vector<std::string> args = {SAMARA_CLI_PATH, "drive", RigPath("sim_hil.toml"), "--url", url, "--time-scale", "10"};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

// sim_hil at 10x, stopped by `sig` while the supply is on at 2.53 V and the
// turntable at 18.8 rad/s: safe final states, ramped, exit 128 + sig.
void StopMidStepLeavesTheRigSafe(int sig, const std::string& name, int port) {
  const std::string url = Url(port);
  Listener listener(url);
  ASSERT_TRUE(listener.lcm.good());
  const std::string dir = TempDir();
  Child c = Spawn(DriveHil(url), dir + "/out.txt");
  ASSERT_GT(c.pid, 0);
  ASSERT_TRUE(listener.WaitFor(&Listener::MidStep, std::chrono::seconds(30)))
      << "never mid-step: " << ReadFile(c.out_path);
  kill(c.pid, sig);
  const Ending end = WaitEnd(c.pid, std::chrono::seconds(30));
  listener.Finish();
  const std::string out = ReadFile(c.out_path);
  EXPECT_TRUE(end.exited && end.code == 128 + sig) << end << "\n" << out;
  EXPECT_NE(out.find("ramping the turntable to zero, supply off"), std::string::npos) << out;
  EXPECT_NE(out.find("samara: stopped by " + name), std::string::npos) << out;
  // The first of three trials was running.
  EXPECT_NE(out.find("schedule stopped in step 1 of 3"), std::string::npos) << out;
  ExpectSafeFinalStates(listener);
  EXPECT_GE(RampStates(listener, 18.8), 2);
  {
    std::lock_guard<std::mutex> l(listener.mu);
    if (!listener.turntable.empty() && !listener.supply.empty()) {
      const auto& tt = listener.turntable.back();
      samara::supply_state_t sup = listener.supply.back();
      for (auto it = listener.supply.rbegin(); it != listener.supply.rend(); ++it) {
        if (it->channel == 1) {
          sup = *it;
          break;
        }
      }
      std::printf("%s: %s; last turntable_state_t: commanded %.3f rad/s, measured %.3f rad/s; last supply_state_t: "
                  "channel %d output %s, %.3f V measured\n",
                  name.c_str(), end.exited ? ("exit " + std::to_string(end.code)).c_str() : "killed",
                  tt.commanded_rate_rad_per_s, tt.rate_rad_per_s, sup.channel, sup.output_on ? "on" : "off",
                  sup.measured_voltage_V);
    }
  }
  std::filesystem::remove_all(dir);
}

TEST(DriveCli, SigintMidStepStopsSafelyExit130) { StopMidStepLeavesTheRigSafe(SIGINT, "SIGINT", 7740); }
TEST(DriveCli, SigtermMidStepStopsSafelyExit143) { StopMidStepLeavesTheRigSafe(SIGTERM, "SIGTERM", 7741); }
TEST(DriveCli, SighupMidStepStopsSafelyExit129) { StopMidStepLeavesTheRigSafe(SIGHUP, "SIGHUP", 7742); }
TEST(DriveCli, SigquitMidStepStopsSafelyExit131) { StopMidStepLeavesTheRigSafe(SIGQUIT, "SIGQUIT", 7743); }

TEST(DriveCli, SecondSignalDoesNotCutTheSafeStopShort) {
  const std::string url = Url(7744);
  Listener listener(url);
  const std::string dir = TempDir();
  Child c = Spawn(DriveHil(url), dir + "/out.txt");
  ASSERT_TRUE(listener.WaitFor(&Listener::MidStep, std::chrono::seconds(30))) << ReadFile(c.out_path);
  kill(c.pid, SIGINT);
  // The ramp from 18.8 rad/s at 5 rad/s² takes 3.8 s of rig time (0.38 s
  // wall at 10x): the second and third signals land during it.
  std::this_thread::sleep_for(std::chrono::milliseconds(60));
  kill(c.pid, SIGTERM);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  kill(c.pid, SIGINT);
  const Ending end = WaitEnd(c.pid, std::chrono::seconds(30));
  listener.Finish();
  const std::string out = ReadFile(c.out_path);
  EXPECT_TRUE(end.exited && end.code == 130) << end << "\n" << out;  // the first signal's status
  EXPECT_NE(out.find("already stopping safely"), std::string::npos) << out;
  ExpectSafeFinalStates(listener);
  EXPECT_GE(RampStates(listener, 18.8), 10);
}

TEST(DriveCli, SighupIgnoredAtStartStaysIgnoredAsUnderNohup) {
  const std::string url = Url(7745);
  Listener listener(url);
  const std::string dir = TempDir();
  SpawnOptions o;
  o.ignore_hup = true;
  Child c = Spawn(DriveHil(url), dir + "/out.txt", o);
  ASSERT_TRUE(listener.WaitFor(&Listener::MidStep, std::chrono::seconds(30))) << ReadFile(c.out_path);
  kill(c.pid, SIGHUP);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_TRUE(Running(c.pid));
  EXPECT_TRUE(listener.MidStep());
  kill(c.pid, SIGINT);
  const Ending end = WaitEnd(c.pid, std::chrono::seconds(30));
  listener.Finish();
  EXPECT_TRUE(end.exited && end.code == 130) << end << "\n" << ReadFile(c.out_path);
  ExpectSafeFinalStates(listener);
}

// The reader of the drive's output goes away mid-step (`| head -1`, a
// closed `tee`): no death by SIGPIPE; a safe stop, exit 141.
void ReaderGoneMidStepStopsSafely(bool stderr_too, int port) {
  const std::string url = Url(port);
  Listener listener(url);
  const std::string dir = TempDir();
  int fds[2];
  ASSERT_EQ(pipe2(fds, O_CLOEXEC), 0);  // the child must not hold the read end
  SpawnOptions o;
  o.stdout_fd = fds[1];
  if (stderr_too) o.stderr_fd = fds[1];
  // --duration: today's drive would stop safely at 60 s and die writing its
  // summary; this one must stop as soon as the reader is gone.
  Child c = Spawn(DriveHil(url, {"--duration", "60"}), dir + "/out.txt", o);
  close(fds[1]);
  // Read like `head` until mid-step, then go away.
  std::atomic<bool> reading{true};
  std::string read_text;
  std::thread reader([&] {
    char buf[4096];
    while (reading) {
      pollfd p{fds[0], POLLIN, 0};
      if (poll(&p, 1, 20) > 0) {
        const ssize_t n = read(fds[0], buf, sizeof buf);
        if (n <= 0) break;
        read_text.append(buf, static_cast<size_t>(n));
      }
    }
  });
  const bool mid = listener.WaitFor(&Listener::MidStep, std::chrono::seconds(30));
  reading = false;
  reader.join();
  close(fds[0]);
  ASSERT_TRUE(mid) << read_text << ReadFile(c.out_path);
  const auto closed_at = Clock::now();
  const Ending end = WaitEnd(c.pid, std::chrono::seconds(30));
  const double stop_wall_s = std::chrono::duration<double>(Clock::now() - closed_at).count();
  listener.Finish();
  const std::string out = ReadFile(c.out_path);
  EXPECT_TRUE(end.exited && end.code == 141) << end << "\n" << out;
  // Well before the duration (6 s wall at 10x): the ramp and the coast.
  EXPECT_LT(stop_wall_s, 3.0);
  if (stderr_too) {
    EXPECT_NE(read_text.find("running"), std::string::npos) << read_text;
  } else {
    EXPECT_NE(out.find("stopped by SIGPIPE (stdout or stderr closed)"), std::string::npos) << out;
  }
  ExpectSafeFinalStates(listener);
  EXPECT_GE(RampStates(listener, 18.8), 2);
  std::filesystem::remove_all(dir);
}

TEST(DriveCli, OutputPipeClosedMidStepStopsSafelyNoSigpipeDeath) { ReaderGoneMidStepStopsSafely(true, 7746); }
TEST(DriveCli, StdoutPipeClosedMidStepStopsSafelyNoSigpipeDeath) { ReaderGoneMidStepStopsSafely(false, 7747); }

TEST(DriveCli, SecondRigOnABusyUrlIsRefusedNamingTheFirst) {
  const std::string url = Url(7748);
  Listener listener(url);
  const std::string dir = TempDir();
  Child first = Spawn(DriveHil(url), dir + "/first.txt");
  ASSERT_TRUE(listener.WaitFor(&Listener::Moving, std::chrono::seconds(30))) << ReadFile(first.out_path);

  const auto t0 = Clock::now();
  Child second = Spawn({SAMARA_CLI_PATH, "drive", RigPath("sim_wing.toml"), "--url", url, "--time-scale", "10"},
                       dir + "/second.txt");
  const Ending refused = WaitEnd(second.pid, std::chrono::seconds(30));
  const double refused_after_s = std::chrono::duration<double>(Clock::now() - t0).count();
  const std::string out = ReadFile(second.out_path);
  EXPECT_TRUE(refused.exited && refused.code == 1) << refused << "\n" << out;
  EXPECT_NE(out.find("samara: " + url + " already carries a rig: rig 'sim_hil'"), std::string::npos) << out;
  EXPECT_NE(out.find("on host " + HostName() + ", pid " + std::to_string(first.pid)), std::string::npos) << out;
  EXPECT_NE(out.find("--allow-shared-url"), std::string::npos) << out;
  EXPECT_EQ(out.find("running"), std::string::npos) << out;
  EXPECT_LT(refused_after_s, 5.0);
  EXPECT_EQ(listener.SessionIds().size(), 1u);  // the refused drive published nothing

  // With the override both run: two sessions on the URL, each exits as asked.
  Child shared = Spawn({SAMARA_CLI_PATH, "drive", RigPath("sim_wing.toml"), "--url", url, "--time-scale", "10",
                        "--duration", "3", "--allow-shared-url"},
                       dir + "/shared.txt");
  const Ending shared_end = WaitEnd(shared.pid, std::chrono::seconds(30));
  const std::string shared_out = ReadFile(shared.out_path);
  EXPECT_TRUE(shared_end.exited && shared_end.code == 0) << shared_end << "\n" << shared_out;
  EXPECT_NE(shared_out.find("sharing the URL as asked (--allow-shared-url)"), std::string::npos) << shared_out;
  EXPECT_NE(shared_out.find("rig 'sim_hil'"), std::string::npos) << shared_out;
  EXPECT_TRUE(Running(first.pid));
  kill(first.pid, SIGINT);
  const Ending first_end = WaitEnd(first.pid, std::chrono::seconds(30));
  listener.Finish();
  EXPECT_TRUE(first_end.exited && first_end.code == 130) << first_end << "\n" << ReadFile(first.out_path);
  EXPECT_EQ(listener.SessionIds().size(), 2u);
  std::lock_guard<std::mutex> l(listener.mu);
  std::set<std::string> rigs;
  for (const auto& s : listener.sessions) rigs.insert(s.rig_name);
  EXPECT_EQ(rigs, (std::set<std::string>{"sim_hil", "sim_wing"}));
  std::filesystem::remove_all(dir);
}

// An older tool or a stray process publishing rig states does not announce
// itself; commands are not a rig.
TEST(DriveCli, UnannouncedPublisherRefusedButCommandersAreNot) {
  const std::string url = Url(7749);
  lcm::LCM other(url);
  ASSERT_TRUE(other.good());
  std::atomic<bool> publishing{true};
  std::atomic<bool> states{true};
  std::thread t([&] {
    while (publishing) {
      samara::turntable_state_t s{};
      samara::turntable_command_t cmd{};
      if (states) other.publish(samara::channels::kTurntableState, &s);
      cmd.utime = 1;  // unsigned and long stale: foreign, never obeyed
      other.publish(samara::channels::kTurntableCommand, &cmd);
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  });
  const std::string dir = TempDir();
  Child c = Spawn({SAMARA_CLI_PATH, "drive", RigPath("sim_wing.toml"), "--url", url, "--time-scale", "10",
                   "--duration", "1"},
                  dir + "/out.txt");
  Ending end = WaitEnd(c.pid, std::chrono::seconds(30));
  std::string out = ReadFile(c.out_path);
  EXPECT_TRUE(end.exited && end.code == 1) << end << "\n" << out;
  EXPECT_NE(out.find("rig channels are being published there by a process that does not announce itself"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("SAMARA_TURNTABLE_STATE ("), std::string::npos) << out;
  EXPECT_EQ(out.find("SAMARA_TURNTABLE_CMD"), std::string::npos) << out;

  states = false;
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  c = Spawn({SAMARA_CLI_PATH, "drive", RigPath("sim_wing.toml"), "--url", url, "--time-scale", "10", "--duration", "1"},
            dir + "/out2.txt");
  end = WaitEnd(c.pid, std::chrono::seconds(30));
  publishing = false;
  t.join();
  out = ReadFile(c.out_path);
  EXPECT_TRUE(end.exited && end.code == 0) << end << "\n" << out;
  EXPECT_NE(out.find("ended: duration"), std::string::npos) << out;
  // Commands from the bus are a commander's, not a rig's, and change nothing.
  EXPECT_NE(out.find("foreign commands on SAMARA_TURNTABLE_CMD (external control is off)"), std::string::npos)
      << out;
  std::filesystem::remove_all(dir);
}

// Runs `samara drive` on a rig text over memq:// and returns (exit code, output).
std::pair<int, std::string> DriveRig(const std::string& text, const std::vector<std::string>& extra = {}) {
  const std::string dir = TempDir();
  const std::string rig = dir + "/rig.toml";
  std::ofstream(rig) << text;
  std::vector<std::string> args = {SAMARA_CLI_PATH, "drive", rig, "--url", "memq://"};
  args.insert(args.end(), extra.begin(), extra.end());
  Child c = Spawn(args, dir + "/out.txt");
  const Ending end = WaitEnd(c.pid, std::chrono::seconds(30));
  std::string out = ReadFile(dir + "/out.txt");
  std::filesystem::remove_all(dir);
  return {end.exited ? end.code : -1, out};
}

std::string SimWingText() { return ReadFile(RigPath("sim_wing.toml")); }

TEST(DriveCli, UnknownUriSchemeIsAClearError) {
  std::string t = SimWingText();
  t.replace(t.find("uri = \"sim://\""), 14, "uri = \"warp://x\"");
  auto [code, out] = DriveRig(t);
  EXPECT_EQ(code, 1);
  EXPECT_NE(out.find("samara: "), std::string::npos) << out;
  EXPECT_NE(out.find("rig.toml:23:7: devices.load_cell.uri: unknown URI scheme 'warp://'"), std::string::npos) << out;
  EXPECT_EQ(out.find("running"), std::string::npos) << out;
}

TEST(DriveCli, MissingDeviceKindIsAClearError) {
  std::string t = SimWingText();
  t.replace(t.find("kind = \"turntable\""), 18, "");
  auto [code, out] = DriveRig(t);
  EXPECT_EQ(code, 1);
  EXPECT_NE(out.find("[devices.turntable]: missing key 'kind'"), std::string::npos) << out;
}

TEST(DriveCli, ScheduleOverALimitIsRefusedBeforeAnythingMoves) {
  std::string t = SimWingText();
  t.replace(t.find("rate_rad_per_s = 43.982"), 23, "rate_rad_per_s = 60.0");
  auto [code, out] = DriveRig(t);
  EXPECT_EQ(code, 1);
  EXPECT_NE(out.find("experiment.steps[4].rate_rad_per_s: 60 rad/s exceeds limits.max_turntable_rate_rad_per_s"),
            std::string::npos)
      << out;
  EXPECT_EQ(out.find("running"), std::string::npos) << out;
}

TEST(DriveCli, NegativeRateIsRefusedBeforeAnythingMoves) {
  std::string t = SimWingText();
  const size_t at = t.find("rate_rad_per_s = 43.982");
  const int line = 1 + static_cast<int>(std::count(t.begin(), t.begin() + static_cast<long>(at), '\n'));
  t.replace(at, 23, "rate_rad_per_s = -43.982");
  auto [code, out] = DriveRig(t, {"--time-scale", "0"});
  EXPECT_EQ(code, 1) << out;
  EXPECT_NE(out.find("rig.toml:" + std::to_string(line) +
                     ":18: experiment.steps[4].rate_rad_per_s: -43.982 rad/s is negative"),
            std::string::npos)
      << out;
  EXPECT_EQ(out.find("running"), std::string::npos) << out;
}

TEST(DriveCli, RunsAnUnattendedScheduleToTheEndExit0) {
  auto [code, out] = DriveRig(SimWingText(), {"--time-scale", "0"});
  EXPECT_EQ(code, 0) << out;
  EXPECT_NE(out.find("experiment done"), std::string::npos) << out;
  EXPECT_NE(out.find("ended: completed, experiment complete"), std::string::npos) << out;
}

TEST(DriveCli, DurationEndsWithExit0) {
  auto [code, out] = DriveRig(SimWingText(), {"--time-scale", "0", "--duration", "2"});
  EXPECT_EQ(code, 0) << out;
  EXPECT_NE(out.find("ended: duration"), std::string::npos) << out;
}

TEST(DriveCli, DeviceFaultDuringTheScheduleStopsItSafelyExit4) {
  std::string t = SimWingText();
  // The load cell goes silent 8 s into the schedule (one read per 10 ms tick).
  t.replace(t.find("rate_Hz = 1000"), 14, "rate_Hz = 1000\nfault_stop_after_reads = 800");
  auto [code, out] = DriveRig(t, {"--time-scale", "0"});
  EXPECT_EQ(code, 4) << out;
  EXPECT_NE(out.find("device fault: experiment stopped at t="), std::string::npos) << out;
  EXPECT_NE(out.find("fault: load_cell: load_cell: no sample for"), std::string::npos) << out;
  EXPECT_NE(out.find("samara: device fault: load_cell"), std::string::npos) << out;
  EXPECT_NE(out.find("schedule stopped in step 1 of 5 (settle), 0 of 5 steps complete"), std::string::npos) << out;
  EXPECT_EQ(out.find("experiment complete"), std::string::npos) << out;
}

std::string SimPropText() { return ReadFile(RigPath("sim_prop.toml")); }

TEST(DriveCli, SupplyLimitBeyondTheGpdIsRefusedBeforeAnythingMovesExit1) {
  auto emu = samara::emulators::Gpd3303Emulator::Start();
  ASSERT_TRUE(emu.ok()) << emu.status().ToString();
  // sim_prop.toml's 4.5 A limit on a GPD-3303S whose channels are independent.
  std::string t = SimPropText();
  const std::string sim_supply =
      "uri = \"sim://\"\npublish_rate_Hz = 5\nmax_current_A = 6.4     # channels in parallel";
  ASSERT_NE(t.find(sim_supply), std::string::npos);
  t.replace(t.find(sim_supply), sim_supply.size(),
            "uri = \"gpd3303://" + (*emu)->path() + "\"\npublish_rate_Hz = 5");
  auto [code, out] = DriveRig(t);
  EXPECT_EQ(code, 1) << out;
  EXPECT_NE(
      out.find(
          "supply 'supply' (GPD-3303S, independent): max_supply_current_A = 4.5 A is beyond the "
          "instrument's 0–3.2 A range on channel 1; nothing was moved"),
      std::string::npos)
      << out;
  EXPECT_EQ(out.find("running"), std::string::npos) << out;
  EXPECT_FALSE((*emu)->output_on());
}

TEST(DriveCli, TripOnAMeasuredValueStopsSafelyExit4) {
  std::string t = SimPropText();
  t.replace(t.find("rate_Hz = 1000"), 14,
            "rate_Hz = 1000\nfault_at_s = 8.0\nfault_force_N = 400.0");
  t += "\n[trips]\nload_cell_force_fraction = 0.5\n";
  auto [code, out] = DriveRig(t, {"--time-scale", "0"});
  EXPECT_EQ(code, 4) << out;
  EXPECT_NE(out.find("samara: device fault: load_cell: trip: Fz = 4"), std::string::npos) << out;
  EXPECT_NE(out.find("is beyond trips.load_cell_force_fraction = 0.5 of the rated 500 N"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("schedule stopped in step 1 of 12"), std::string::npos) << out;
}

TEST(DriveCli, HelpAndBadOptions) {
  auto [code, out] = DriveRig(SimWingText(), {"--help"});
  EXPECT_EQ(code, 0);
  EXPECT_NE(out.find("--time-scale"), std::string::npos) << out;
  EXPECT_NE(out.find("--duration"), std::string::npos) << out;
  EXPECT_NE(out.find("--allow-shared-url"), std::string::npos) << out;
  auto [code2, out2] = DriveRig(SimWingText(), {"--time-scale", "-1"});
  EXPECT_EQ(code2, 1);
  EXPECT_NE(out2.find("time scale must be >= 0"), std::string::npos) << out2;
}

}  // namespace
