// Headless Chromium driven over the DevTools protocol on a pipe
// (--remote-debugging-pipe: JSON messages ending in NUL, commands on the
// child's fd 3, replies and events on its fd 4), so a test can let a page
// run for as long as it needs, read what it shows, collect its console
// errors and take a screenshot, with no WebSocket and no driver program.
#pragma once

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

extern char** environ;

namespace samara::dashboard::testing {

// Removes a folder a Chromium profile was in. Chromium's helper processes
// may still write into the profile for a moment after the browser has
// quit, which makes one remove_all race them (seen under ASan on a loaded
// machine); so retry for up to 5 s, and never throw.
inline void RemoveBrowserDir(const std::string& dir) {
  for (int k = 0; k < 50; ++k) {
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
    if (!ec) return;
    usleep(100000);
  }
}

class HeadlessChromium {
 public:
  // Starts `chromium` with the flags this machine needs (no sandbox as
  // root, no GPU, no background networking) and a fresh profile.
  HeadlessChromium(const std::string& chromium, const std::string& profile_dir,
                   const std::string& log_path) {
    int to_child[2], from_child[2];
    if (pipe2(to_child, O_CLOEXEC) != 0 || pipe2(from_child, O_CLOEXEC) != 0) return;
    // Above 3 and 4, so the child's dup2 onto 3 and 4 always clears
    // close-on-exec; every original closes at exec.
    for (int* fd : {&to_child[0], &to_child[1], &from_child[0], &from_child[1]}) {
      const int high = fcntl(*fd, F_DUPFD_CLOEXEC, 10);
      close(*fd);
      *fd = high;
    }
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, to_child[0], 3);
    posix_spawn_file_actions_adddup2(&fa, from_child[1], 4);
    posix_spawn_file_actions_addopen(&fa, 1, log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    std::vector<std::string> args = {chromium,
                                     "--headless",
                                     "--no-sandbox",
                                     "--disable-gpu",
                                     "--disable-quic",
                                     "--no-first-run",
                                     "--disable-background-networking",
                                     "--disable-component-update",
                                     "--disable-sync",
                                     "--disable-dev-shm-usage",
                                     "--user-data-dir=" + profile_dir,
                                     "--remote-debugging-pipe",
                                     "about:blank"};
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    if (posix_spawn(&pid_, args[0].c_str(), &fa, nullptr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&fa);
    close(to_child[0]);
    close(from_child[1]);
    write_fd_ = to_child[1];
    read_fd_ = from_child[0];
    fcntl(read_fd_, F_SETFL, O_NONBLOCK);
  }

  ~HeadlessChromium() {
    if (write_fd_ >= 0) close(write_fd_);
    if (read_fd_ >= 0) close(read_fd_);
    if (pid_ > 0) {
      // Closing the pipe asks Chromium to quit; give it a moment, then insist.
      for (int k = 0; k < 50; ++k) {
        if (waitpid(pid_, nullptr, WNOHANG) == pid_) return;
        usleep(100000);
      }
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }

  bool started() const { return pid_ > 0; }

  // Sends a command and waits for its reply; events that arrive meanwhile
  // are kept (events()). Returns the reply's "result", or the reply itself
  // when it is an error; null on timeout.
  nlohmann::json Call(const std::string& method, nlohmann::json params = nlohmann::json::object(),
                      const std::string& session = "", double timeout_s = 30) {
    const int id = ++last_id_;
    nlohmann::json m = {{"id", id}, {"method", method}, {"params", std::move(params)}};
    if (!session.empty()) m["sessionId"] = session;
    std::string text = m.dump();
    text.push_back('\0');
    size_t off = 0;
    while (off < text.size()) {
      const ssize_t n = write(write_fd_, text.data() + off, text.size() - off);
      if (n <= 0) return nullptr;
      off += static_cast<size_t>(n);
    }
    const auto deadline =
        std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (std::chrono::steady_clock::now() < deadline) {
      for (nlohmann::json& r : Read(50)) {
        if (r.contains("id") && r["id"] == id) {
          return r.contains("result") ? r["result"] : r;
        }
        events_.push_back(std::move(r));
      }
    }
    return nullptr;
  }

  // Collects events for `seconds`.
  void Pump(double seconds) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < deadline) {
      for (nlohmann::json& r : Read(50)) events_.push_back(std::move(r));
    }
  }

  const std::vector<nlohmann::json>& events() const { return events_; }

 private:
  std::vector<nlohmann::json> Read(int timeout_ms) {
    std::vector<nlohmann::json> out;
    pollfd p{read_fd_, POLLIN, 0};
    if (poll(&p, 1, timeout_ms) <= 0) return out;
    char buf[65536];
    for (;;) {
      const ssize_t n = read(read_fd_, buf, sizeof buf);
      if (n <= 0) break;
      pending_.append(buf, static_cast<size_t>(n));
    }
    size_t start = 0;
    for (size_t end; (end = pending_.find('\0', start)) != std::string::npos; start = end + 1) {
      out.push_back(nlohmann::json::parse(pending_.begin() + static_cast<std::ptrdiff_t>(start),
                                          pending_.begin() + static_cast<std::ptrdiff_t>(end),
                                          nullptr, false));
    }
    pending_.erase(0, start);
    return out;
  }

  pid_t pid_ = -1;
  int write_fd_ = -1, read_fd_ = -1;
  int last_id_ = 0;
  std::string pending_;
  std::vector<nlohmann::json> events_;
};

}  // namespace samara::dashboard::testing
