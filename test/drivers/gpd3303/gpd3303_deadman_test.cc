// The GPD-3303S dead-man supervisor against the emulator: however the
// driving process ends without its own stop (SIGKILL, an uncaught exception
// in a thread, SIGINT to its process group, stopped by SIGSTOP), the
// emulator's own state shows the output off; a clean stop and a
// configure-only process (`samara doctor`) leave the line alone, and the
// supervisor does not outlive them.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "drivers/gpd3303/gpd3303_supply.h"
#include "test/emulators/gpd3303/gpd3303_emulator.h"

namespace samara::drivers::gpd3303 {
namespace {

using Clock = std::chrono::steady_clock;
using emulators::Gpd3303Emulator;

struct Driver {
  pid_t pid = -1;
  int out = -1;  // its stdout
  int in = -1;   // its stdin
};

Driver Spawn(const std::string& pty, const std::string& mode, bool own_group = false,
             const std::string& deadman_timeout_s = "") {
  int out[2], in[2];
  EXPECT_EQ(pipe2(out, O_CLOEXEC), 0);
  EXPECT_EQ(pipe2(in, O_CLOEXEC), 0);
  std::vector<std::string> args = {DEADMAN_DRIVER_PATH, pty, mode};
  if (!deadman_timeout_s.empty()) args.push_back(deadman_timeout_s);
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  Driver d;
  d.pid = fork();
  if (d.pid == 0) {
    if (own_group) setpgid(0, 0);
    dup2(out[1], STDOUT_FILENO);
    dup2(in[0], STDIN_FILENO);
    for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGPIPE}) signal(sig, SIG_DFL);
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  if (own_group) setpgid(d.pid, d.pid);  // either side may run first
  close(out[1]);
  close(in[0]);
  d.out = out[0];
  d.in = in[1];
  return d;
}

// One line of the driver's stdout, within `timeout`.
std::string ReadLine(int fd, std::chrono::seconds timeout) {
  std::string line;
  const auto end = Clock::now() + timeout;
  while (Clock::now() < end) {
    pollfd p{fd, POLLIN, 0};
    if (poll(&p, 1, 50) <= 0) continue;
    char c = 0;
    if (read(fd, &c, 1) != 1) break;
    if (c == '\n') return line;
    line += c;
  }
  return line;
}

// The pid in "ready 1234".
pid_t PidIn(const std::string& line) {
  const size_t space = line.find(' ');
  return space == std::string::npos ? -1 : static_cast<pid_t>(std::stoi(line.substr(space + 1)));
}

bool WaitFor(const std::function<bool()>& done, std::chrono::milliseconds timeout) {
  const auto end = Clock::now() + timeout;
  while (!done()) {
    if (Clock::now() >= end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

// Exited: no such process, or a zombie its new parent has not reaped yet.
bool Gone(pid_t pid) {
  if (kill(pid, 0) != 0 && errno == ESRCH) return true;
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
  const size_t paren = text.rfind(')');
  return paren == std::string::npos || (paren + 2 < text.size() && text[paren + 2] == 'Z');
}

int Reap(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return status;
}

class Gpd3303DeadmanTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto e = Gpd3303Emulator::Start({});
    ASSERT_TRUE(e.ok()) << e.status().ToString();
    emulator_ = std::move(*e);
  }
  // Starts the driver in `mode` and waits for the output on (emulator side).
  Driver StartOn(const std::string& mode, bool own_group = false, const std::string& timeout = "") {
    Driver d = Spawn(emulator_->path(), mode, own_group, timeout);
    const std::string ready = ReadLine(d.out, std::chrono::seconds(20));
    EXPECT_EQ(ready.rfind("ready ", 0), 0u) << "driver said: '" << ready << "'";
    supervisor_ = PidIn(ready);
    EXPECT_GT(supervisor_, 0);
    EXPECT_TRUE(emulator_->output_on());
    EXPECT_NEAR(emulator_->set_voltage_V(1), 2.0, 1e-9);
    return d;
  }
  // The emulator's own output state goes off within 1 s of `since`.
  void ExpectOffWithinOneSecond(Clock::time_point since) {
    ASSERT_TRUE(WaitFor([&] { return !emulator_->output_on(); }, std::chrono::seconds(5)))
        << "the output is still on 5 s later";
    const auto took = std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - since);
    std::printf("output off %lld ms after the driver's end\n", static_cast<long long>(took.count()));
    EXPECT_LT(took.count(), 1000);
    // It reads STATUS? back and leaves.
    EXPECT_TRUE(WaitFor([&] { return Gone(supervisor_); }, std::chrono::seconds(10)));
  }

  std::unique_ptr<Gpd3303Emulator> emulator_;
  pid_t supervisor_ = -1;
};

TEST_F(Gpd3303DeadmanTest, SigkillOfTheDrivingProcessSwitchesTheOutputOff) {
  Driver d = StartOn("on");
  ASSERT_EQ(kill(d.pid, SIGKILL), 0);
  const auto killed = Clock::now();
  ExpectOffWithinOneSecond(killed);
  EXPECT_TRUE(WIFSIGNALED(Reap(d.pid)));
}

TEST_F(Gpd3303DeadmanTest, UncaughtExceptionInAWorkerThreadSwitchesTheOutputOff) {
  Driver d = StartOn("throw");
  const int status = Reap(d.pid);
  const auto died = Clock::now();
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGABRT);
  ExpectOffWithinOneSecond(died);
}

TEST_F(Gpd3303DeadmanTest, SigintToTheProcessGroupLeavesTheSupervisorToActOnIt) {
  // The terminal's Ctrl-C goes to the whole foreground group. This driver
  // has no stop handler, so SIGINT kills it; the supervisor, in a session
  // of its own, must survive it to switch the output off.
  Driver d = StartOn("on", /*own_group=*/true);
  ASSERT_EQ(kill(-d.pid, SIGINT), 0);
  const auto sent = Clock::now();
  EXPECT_TRUE(WIFSIGNALED(Reap(d.pid)));
  ExpectOffWithinOneSecond(sent);
}

TEST_F(Gpd3303DeadmanTest, StoppedProcessLosesTheHeartbeatAndTheOutputGoesOff) {
  Driver d = StartOn("on", false, "0.3");
  ASSERT_EQ(kill(d.pid, SIGSTOP), 0);
  const auto stopped = Clock::now();
  ASSERT_TRUE(WaitFor([&] { return !emulator_->output_on(); }, std::chrono::seconds(5)));
  // Not before the heartbeat timeout.
  EXPECT_GE(Clock::now() - stopped, std::chrono::milliseconds(250));
  EXPECT_TRUE(WaitFor([&] { return Gone(supervisor_); }, std::chrono::seconds(10)));
  kill(d.pid, SIGKILL);
  Reap(d.pid);
}

TEST_F(Gpd3303DeadmanTest, CleanStopDisarmsItAndItNeverOutlivesTheProcess) {
  Driver d = Spawn(emulator_->path(), "stop");
  const std::string stopped = ReadLine(d.out, std::chrono::seconds(20));
  ASSERT_EQ(stopped.rfind("stopped ", 0), 0u) << stopped;
  supervisor_ = PidIn(stopped);
  ASSERT_FALSE(emulator_->output_on());
  // Someone switches it on at the panel after the rig was done with it: a
  // disarmed supervisor must not touch the line when the process ends.
  emulator_->PressOutputKey();
  ASSERT_TRUE(emulator_->output_on());
  const uint64_t commands = emulator_->commands();
  ASSERT_EQ(write(d.in, "\n", 1), 1);
  const int status = Reap(d.pid);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  EXPECT_TRUE(Gone(supervisor_)) << "the supervisor outlived a clean shutdown";
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  EXPECT_TRUE(emulator_->output_on());
  EXPECT_EQ(emulator_->commands(), commands);
}

TEST_F(Gpd3303DeadmanTest, ConfigureOnlyNeverSwitchesAnything) {
  // `samara doctor` configures to identify the unit: its outputs are not
  // the rig's yet, so its death must leave them as they were.
  emulator_->PressOutputKey();
  Driver d = Spawn(emulator_->path(), "configure");
  const std::string ready = ReadLine(d.out, std::chrono::seconds(20));
  ASSERT_EQ(ready.rfind("ready ", 0), 0u) << ready;
  supervisor_ = PidIn(ready);
  ASSERT_EQ(kill(d.pid, SIGKILL), 0);
  Reap(d.pid);
  EXPECT_TRUE(WaitFor([&] { return Gone(supervisor_); }, std::chrono::seconds(5)));
  const uint64_t commands = emulator_->commands();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  EXPECT_TRUE(emulator_->output_on());
  EXPECT_EQ(emulator_->commands(), commands);
}

TEST_F(Gpd3303DeadmanTest, ASupervisorThatIsGoneFailsTheNextReading) {
  auto made = CreateGpd3303Supply("gpd3303://" + emulator_->path(), toml::table{{"reply_timeout_s", 0.5}});
  ASSERT_TRUE(made.ok()) << made.status().ToString();
  auto& supply = static_cast<Gpd3303Supply&>(**made);
  ASSERT_TRUE(supply.Configure().ok());
  ASSERT_TRUE(supply.Start().ok());
  ASSERT_TRUE(supply.deadman_armed());
  ASSERT_TRUE(supply.ReadChannel(1).ok());
  const pid_t pid = supply.deadman_pid();
  ASSERT_GT(pid, 0);
  ASSERT_EQ(kill(pid, SIGKILL), 0);
  // The heartbeat notices within a beat or two; from then on the supply is
  // unguarded, and says so.
  Status last;
  ASSERT_TRUE(WaitFor(
      [&] {
        Result<SupplyChannelState> r = supply.ReadChannel(1);
        last = r.status();
        return !r.ok();
      },
      std::chrono::seconds(5)));
  EXPECT_EQ(last.code(), StatusCode::kUnavailable);
  EXPECT_NE(last.message().find("dead-man"), std::string::npos) << last.ToString();
  EXPECT_FALSE(supply.SetOutput(true).ok());
  // Switching off still works.
  EXPECT_TRUE(supply.SetOutput(false).ok());
  EXPECT_TRUE(supply.Stop().ok());
}

}  // namespace
}  // namespace samara::drivers::gpd3303
