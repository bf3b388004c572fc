// Shared by the `samara hil` tests: the CLI as a subprocess, temporary
// folders, files.
#pragma once

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace samara::testing {

namespace fs = std::filesystem;

inline std::string Datasets(const std::string& rel) {
  return std::string(SAMARA_DATASETS_DIR) + "/" + rel;
}

inline std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Starts `program args…` with stdout+stderr to `out`, stdin /dev/null and
// every stop signal at its default, as a shell would start it.
inline pid_t SpawnToFile(const std::vector<std::string>& full, const std::string& out) {
  const pid_t pid = fork();
  if (pid == 0) {
    const int o = open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int i = open("/dev/null", O_RDONLY);
    dup2(o, 1);
    dup2(o, 2);
    dup2(i, 0);
    for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGPIPE}) signal(sig, SIG_DFL);
    std::vector<char*> argv;
    for (const std::string& a : full) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

// Runs `program args…` with stdout+stderr to `out` and stdin /dev/null; the
// exit code (128 + signal when killed), or -1 after `timeout`.
inline std::pair<int, std::string> RunProgram(
    const std::vector<std::string>& full, const std::string& out,
    std::chrono::seconds timeout = std::chrono::seconds(240)) {
  const pid_t pid = SpawnToFile(full, out);
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) {
      const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      return {code, ReadFile(out)};
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  ADD_FAILURE() << full[0] << " timed out";
  return {-1, ReadFile(out)};
}

// RunProgram, with `signal` sent after `after`.
inline std::pair<int, std::string> RunProgramSignalled(const std::vector<std::string>& full,
                                                       const std::string& out, int sig,
                                                       std::chrono::milliseconds after) {
  const pid_t pid = SpawnToFile(full, out);
  std::this_thread::sleep_for(after);
  kill(pid, sig);
  int status = 0;
  waitpid(pid, &status, 0);
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return {code, ReadFile(out)};
}

inline std::pair<int, std::string> RunSamara(const std::vector<std::string>& args,
                                             const std::string& out) {
  std::vector<std::string> full = {SAMARA_CLI_PATH};
  full.insert(full.end(), args.begin(), args.end());
  return RunProgram(full, out);
}

class TempDirTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/samara_hil_test_XXXXXX";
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

// A short session: three 10 s trials at the hover setpoint, robot `mass_kg`.
inline std::string ShortHilPlan(double mass_kg, const std::string& extra = "") {
  return "[campaign]\nname = \"hil_short\"\n[hil]\nmass_kg = " + std::to_string(mass_kg) +
         "\n[[configs]]\nkind = \"hil\"\nconfig = \"hover\"\nrates_rad_per_s = [18.8]\n"
         "voltage_V = 2.53\nrepeats = 3\nrest_s = 2.0\nsettle_s = 6.0\nmeasure_s = 10.0\n" +
         extra;
}

}  // namespace samara::testing
