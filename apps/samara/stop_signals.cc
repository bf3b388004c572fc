#include "apps/samara/stop_signals.h"

#include "apps/samara/commands.h"
#include "apps/samara/exit_codes.h"

#include <poll.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <thread>
#include <vector>

namespace samara::cli {
namespace {

// Lock-free, so the handler may touch them.
std::atomic<bool> g_requested{false};
std::atomic<int> g_signal{0};
std::atomic<int> g_count{0};
std::atomic<bool> g_watcher_started{false};
static_assert(std::atomic<bool>::is_always_lock_free && std::atomic<int>::is_always_lock_free);

void Record(int signal_number) {
  int none = 0;
  g_signal.compare_exchange_strong(none, signal_number);
  g_requested.store(true);
  if (g_count.fetch_add(1) >= 1) {
    // write(2) is async-signal-safe; stdio is not. A closed stderr makes
    // this fail quietly (SIGPIPE is ignored).
    static const char kAgain[] =
        "samara: already stopping safely (supply off, turntable ramping to zero); the stop runs to its end\n";
    const ssize_t n = ::write(STDERR_FILENO, kAgain, sizeof kAgain - 1);
    (void)n;
  }
}

void OnStopSignal(int signal_number) {
  const int saved_errno = errno;
  Record(signal_number);
  errno = saved_errno;
}

bool IsPipeOrSocket(int fd) {
  struct stat st {};
  return ::fstat(fd, &st) == 0 && (S_ISFIFO(st.st_mode) || S_ISSOCK(st.st_mode));
}

// A pipe whose reader is gone polls POLLERR on its write end; a stream
// socket whose peer closed polls POLLHUP. Terminals are left to SIGHUP;
// files never close under us.
void WatchOutputs(std::vector<int> fds) {
  while (!fds.empty()) {
    std::vector<pollfd> p;
    for (int fd : fds) p.push_back({fd, 0, 0});
    const int n = ::poll(p.data(), p.size(), 100);
    if (n <= 0) continue;  // timeout or EINTR (a signal landed on this thread)
    std::vector<int> still;
    for (const pollfd& q : p) {
      if (q.revents & (POLLERR | POLLHUP)) {
        Record(SIGPIPE);
        return;  // one request is enough
      }
      if (!(q.revents & POLLNVAL)) still.push_back(q.fd);
    }
    fds.swap(still);
  }
}

}  // namespace

void StopSignals::Install() {
  g_requested.store(false);
  g_signal.store(0);
  g_count.store(0);

  struct sigaction sa {};
  sa.sa_handler = &OnStopSignal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: a blocking wait returns early
  // The terminal's job-control stops (Ctrl-Z, a background read or write)
  // are stop requests too: a suspended process would hold the supply on.
  for (int sig : {SIGINT, SIGTERM, SIGQUIT, SIGTSTP, SIGTTIN, SIGTTOU}) sigaction(sig, &sa, nullptr);
  struct sigaction hup {};
  sigaction(SIGHUP, nullptr, &hup);
  if (hup.sa_handler != SIG_IGN) sigaction(SIGHUP, &sa, nullptr);  // nohup's choice stands

  struct sigaction ignore {};
  ignore.sa_handler = SIG_IGN;
  sigemptyset(&ignore.sa_mask);
  sigaction(SIGPIPE, &ignore, nullptr);

  if (!g_watcher_started.exchange(true)) {
    std::vector<int> fds;
    for (int fd : {STDOUT_FILENO, STDERR_FILENO}) {
      if (IsPipeOrSocket(fd)) fds.push_back(fd);
    }
    // Detached: it touches only the atomics above, and the process may
    // exit while it waits in poll().
    if (!fds.empty()) std::thread(WatchOutputs, std::move(fds)).detach();
  }
}

const std::atomic<bool>* StopSignals::requested() { return &g_requested; }
const std::atomic<int>* StopSignals::signal_number() { return &g_signal; }
int StopSignals::count() { return g_count.load(); }
void StopSignals::Request(int signal_number) { Record(signal_number); }

void ThrowIfUnsafe(const std::vector<std::string>& unconfirmed) {
  if (unconfirmed.empty()) return;
  for (size_t i = 0; i + 1 < unconfirmed.size(); ++i) std::fprintf(stderr, "samara: UNSAFE: %s\n", unconfirmed[i].c_str());
  throw CommandError{"UNSAFE: " + unconfirmed.back(), kExitUnsafe};
}

std::string SignalName(int signal_number) {
  switch (signal_number) {
    case SIGINT: return "SIGINT";
    case SIGTERM: return "SIGTERM";
    case SIGHUP: return "SIGHUP";
    case SIGQUIT: return "SIGQUIT";
    case SIGPIPE: return "SIGPIPE";
    case SIGTSTP: return "SIGTSTP";
    case SIGTTIN: return "SIGTTIN";
    case SIGTTOU: return "SIGTTOU";
  }
  return "signal " + std::to_string(signal_number);
}

}  // namespace samara::cli
