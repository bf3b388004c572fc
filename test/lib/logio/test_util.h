// Helpers shared by the lib/logio tests: temp dirs, whole-file I/O and
// child processes (lcm-logger, lcm-logplayer, samara).
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern char** environ;

namespace samara::logio::testing {

inline std::filesystem::path MakeTempDir(const std::string& tag) {
  std::string templ = (std::filesystem::temp_directory_path() / ("samara-" + tag + "-XXXXXX")).string();
  char* dir = ::mkdtemp(templ.data());
  return dir != nullptr ? std::filesystem::path(dir) : std::filesystem::path();
}

inline std::vector<uint8_t> ReadAll(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::vector<uint8_t>(std::istreambuf_iterator<char>(in), {});
}

inline void WriteAll(const std::filesystem::path& p, const std::vector<uint8_t>& bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

inline std::string ReadText(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// A child process; stdout/stderr go to files when given. With
// `own_process_group` it leads a process group of its own, which
// SignalGroup() signals as a whole, as Ctrl-C in a terminal does: a wrapper
// script and the program it runs both get the signal.
class Child {
 public:
  Child(const std::vector<std::string>& argv, const std::string& stdout_path = "",
        const std::string& stderr_path = "", bool own_process_group = false) {
    posix_spawnattr_t attr;
    posix_spawnattr_init(&attr);
    if (own_process_group) {
      posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);
      posix_spawnattr_setpgroup(&attr, 0);
    }
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    if (!stdout_path.empty()) {
      posix_spawn_file_actions_addopen(&fa, 1, stdout_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    }
    if (!stderr_path.empty()) {
      posix_spawn_file_actions_addopen(&fa, 2, stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    }
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    if (posix_spawnp(&pid_, args[0], &fa, &attr, args.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&fa);
    posix_spawnattr_destroy(&attr);
    own_group_ = own_process_group;
  }
  ~Child() {
    if (pid_ > 0 && !reaped_) {
      ::kill(own_group_ ? -pid_ : pid_, SIGKILL);
      Wait();
    }
  }
  bool started() const { return pid_ > 0; }
  void Signal(int sig) { ::kill(pid_, sig); }
  void SignalGroup(int sig) { ::kill(own_group_ ? -pid_ : pid_, sig); }
  // Exit status, or 128 + signal.
  int Wait() {
    int status = 0;
    ::waitpid(pid_, &status, 0);
    reaped_ = true;
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }

 private:
  pid_t pid_ = -1;
  bool reaped_ = false;
  bool own_group_ = false;
};

}  // namespace samara::logio::testing
