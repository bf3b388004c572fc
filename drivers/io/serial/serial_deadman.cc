#include "drivers/io/serial/serial_deadman.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>

#include <fmt/format.h>

namespace samara::io {
namespace {

// One heartbeat datagram (SOCK_SEQPACKET keeps them whole).
struct BeatMessage {
  char kind;  // kBeat, kArm, kDisarm
  char pad[7];
  int64_t line_free_ns;  // CLOCK_MONOTONIC, which steady_clock is on Linux
};
constexpr char kBeat = 'B';
constexpr char kArm = 'A';
constexpr char kDisarm = 'D';

// Everything the child needs, made before fork(): the child only reads it.
struct ChildPlan {
  std::string off_command;
  std::string confirm_query;
  int confirm_digit = 0;
  int64_t off_response_ns = 0;
  int64_t confirm_timeout_ns = 0;
  int attempts = 1;
  int64_t beat_timeout_ns = 0;
  std::string said_ended;     // "...: the driver's process ended; "
  std::string said_silent;    // "...: no heartbeat for 0.5 s; "
  std::string said_confirmed;
  std::string said_unconfirmed;
  std::string said_unconfirmable;
};

constexpr int kChildSerialFd = 3;
constexpr int kChildSocketFd = 4;

// --- The child: async-signal-safe calls only from here to _exit. ---

int64_t MonotonicNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

void SleepUntilNs(int64_t when_ns) {
  for (;;) {
    const int64_t left = when_ns - MonotonicNs();
    if (left <= 0) return;
    timespec ts{static_cast<time_t>(left / 1000000000), static_cast<long>(left % 1000000000)};
    nanosleep(&ts, nullptr);
  }
}

int PollMs(int fd, short events, int64_t deadline_ns) {
  for (;;) {
    const int64_t left = deadline_ns - MonotonicNs();
    if (left <= 0) return 0;
    pollfd p{fd, events, 0};
    const int r = poll(&p, 1, static_cast<int>((left + 999999) / 1000000));
    if (r < 0 && errno == EINTR) continue;
    return r < 0 ? -1 : (p.revents & (events | POLLHUP | POLLERR)) != 0 ? 1 : 0;
  }
}

void Say(const std::string& a, const std::string& b) {
  ssize_t n = write(STDERR_FILENO, a.data(), a.size());
  n = write(STDERR_FILENO, b.data(), b.size());
  (void)n;
}

void DrainInput(int fd) {
  char buf[256];
  for (;;) {
    const ssize_t n = read(fd, buf, sizeof buf);
    if (n > 0) continue;
    if (n < 0 && errno == EINTR) continue;
    return;
  }
}

bool WriteAllBy(int fd, const std::string& text, int64_t deadline_ns) {
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = write(fd, text.data() + done, text.size() - done);
    if (n > 0) {
      done += static_cast<size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK) return false;
    if (PollMs(fd, POLLOUT, deadline_ns) <= 0) return false;
  }
  return true;
}

// 1: the reply confirms off, 0: it reads on, -1: no usable reply.
int QueryOff(const ChildPlan& plan, int fd) {
  DrainInput(fd);
  const int64_t deadline = MonotonicNs() + plan.confirm_timeout_ns;
  if (!WriteAllBy(fd, plan.confirm_query, deadline)) return -1;
  char line[64];
  size_t len = 0;
  while (PollMs(fd, POLLIN, deadline) > 0) {
    char buf[64];
    const ssize_t n = read(fd, buf, sizeof buf);
    if (n < 0 && (errno == EINTR || errno == EAGAIN)) continue;
    if (n <= 0) {
      // A tty with VMIN=0 reads 0 when empty; a hung-up line polls POLLHUP.
      pollfd p{fd, POLLIN, 0};
      if (poll(&p, 1, 0) > 0 && (p.revents & POLLHUP)) return -1;
      continue;
    }
    for (ssize_t i = 0; i < n; ++i) {
      const char c = buf[i];
      if (c == '\r' || c == '\n') {
        if (len == 0) continue;  // the LF of a CR LF, or a blank line
        int digit = 0;
        for (size_t k = 0; k < len; ++k) {
          if (line[k] < '0' || line[k] > '9') continue;
          if (digit++ == plan.confirm_digit) return line[k] == '0' ? 1 : 0;
        }
        return -1;
      }
      if (len < sizeof line) line[len++] = c;
    }
  }
  return -1;
}

// Switches the instrument off, says how it went, and exits.
[[noreturn]] void Act(const ChildPlan& plan, const std::string& why, int64_t line_free_ns) {
  const int fd = kChildSerialFd;
  // The line is never busy for longer than a reply may take; a later time
  // is not believed.
  SleepUntilNs(std::min(line_free_ns, MonotonicNs() + plan.confirm_timeout_ns));
  int outcome = -1;
  for (int attempt = 0; attempt < plan.attempts && outcome != 1; ++attempt) {
    DrainInput(fd);
    (void)WriteAllBy(fd, plan.off_command, MonotonicNs() + plan.confirm_timeout_ns);
    SleepUntilNs(MonotonicNs() + plan.off_response_ns);
    if (plan.confirm_query.empty()) break;
    outcome = QueryOff(plan, fd);
    // The query keeps the unit busy as long as an off command would.
    if (outcome != 1) SleepUntilNs(MonotonicNs() + plan.off_response_ns);
  }
  if (plan.confirm_query.empty()) {
    Say(why, plan.said_unconfirmable);
    _exit(2);
  }
  Say(why, outcome == 1 ? plan.said_confirmed : plan.said_unconfirmed);
  _exit(outcome == 1 ? 0 : 1);
}

[[noreturn]] void ChildMain(const ChildPlan& plan, int serial_fd, int socket_fd) {
  // Out of the terminal's session: Ctrl-C, Ctrl-Z and a hang-up of the
  // foreground group reach only the driver.
  (void)setsid();
  struct sigaction ignore {};
  ignore.sa_handler = SIG_IGN;
  sigemptyset(&ignore.sa_mask);
  for (int sig : {SIGINT, SIGQUIT, SIGTERM, SIGHUP, SIGTSTP, SIGTTIN, SIGTTOU, SIGPIPE, SIGUSR1, SIGUSR2}) {
    sigaction(sig, &ignore, nullptr);
  }
  sigset_t none;
  sigemptyset(&none);
  sigprocmask(SIG_SETMASK, &none, nullptr);

  // Only the serial line, the heartbeat and stderr stay open.
  const int serial = fcntl(serial_fd, F_DUPFD, 16);
  const int sock = fcntl(socket_fd, F_DUPFD, 16);
  if (serial < 0 || sock < 0) _exit(3);
  dup2(serial, kChildSerialFd);
  dup2(sock, kChildSocketFd);
  const int null_fd = open("/dev/null", O_RDWR);
  if (null_fd >= 0) {
    dup2(null_fd, STDIN_FILENO);
    dup2(null_fd, STDOUT_FILENO);
  }
  close_range(kChildSocketFd + 1, ~0U, 0);

  bool armed = false;
  int64_t last_beat = MonotonicNs();
  int64_t line_free = 0;
  for (;;) {
    int timeout_ms = -1;
    if (armed) {
      const int64_t left = last_beat + plan.beat_timeout_ns - MonotonicNs();
      if (left <= 0) Act(plan, plan.said_silent, line_free);
      timeout_ms = static_cast<int>((left + 999999) / 1000000);
    }
    pollfd p{kChildSocketFd, POLLIN, 0};
    const int r = poll(&p, 1, timeout_ms);
    if (r < 0 && errno == EINTR) continue;
    if (r == 0) continue;  // the loop's top judges the silence
    BeatMessage m{};
    const ssize_t n = r < 0 ? -1 : recv(kChildSocketFd, &m, sizeof m, 0);
    if (n < 0 && (errno == EINTR || errno == EAGAIN)) continue;
    if (n <= 0) {
      // EOF (or a broken socket): the driver's process is gone.
      if (armed) Act(plan, plan.said_ended, line_free);
      _exit(0);
    }
    last_beat = MonotonicNs();
    if (static_cast<size_t>(n) == sizeof m) line_free = std::max(line_free, m.line_free_ns);
    if (m.kind == kArm) armed = true;
    if (m.kind == kDisarm) armed = false;
  }
}

}  // namespace

Result<std::unique_ptr<SerialDeadman>> SerialDeadman::Start(int serial_fd, DeadmanOptions options) {
  if (serial_fd < 0) return FailedPreconditionError(options.device + ": dead-man: the serial line is not open");
  if (options.beat_timeout.count() <= 0 || options.attempts < 1) {
    return InvalidArgumentError(options.device + ": dead-man: the beat timeout and attempts must be positive");
  }
  ChildPlan plan;
  plan.off_command = options.off_command;
  plan.confirm_query = options.confirm_query;
  plan.confirm_digit = options.confirm_digit;
  plan.off_response_ns = std::chrono::nanoseconds(options.off_response).count();
  plan.confirm_timeout_ns = std::chrono::nanoseconds(options.confirm_timeout).count();
  plan.attempts = options.attempts;
  plan.beat_timeout_ns = std::chrono::nanoseconds(options.beat_timeout).count();
  const std::string off = options.off_command.substr(0, options.off_command.find_first_of("\r\n"));
  const std::string query = options.confirm_query.substr(0, options.confirm_query.find_first_of("\r\n"));
  plan.said_ended = fmt::format("samara dead-man: {}: the driving process ended without switching it off; ", options.device);
  plan.said_silent = fmt::format("samara dead-man: {}: no heartbeat from the driving process for {} ms; ",
                                 options.device, options.beat_timeout.count());
  plan.said_confirmed = fmt::format("sent {}, {} reads the output off\n", off, query);
  plan.said_unconfirmed = fmt::format(
      "sent {} {} times, {} does not confirm the output off: SWITCH IT OFF BY HAND\n", off, options.attempts, query);
  plan.said_unconfirmable = fmt::format("sent {} (nothing reads it back)\n", off);

  int sv[2];
  if (socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0, sv) != 0) {
    return UnavailableError(fmt::format("{}: dead-man: socketpair: {}", options.device, ErrnoText(errno)));
  }
  const pid_t pid = fork();
  if (pid < 0) {
    const int err = errno;
    close(sv[0]);
    close(sv[1]);
    return UnavailableError(fmt::format("{}: dead-man: fork: {}", options.device, ErrnoText(err)));
  }
  if (pid == 0) ChildMain(plan, serial_fd, sv[1]);
  close(sv[1]);
  return std::unique_ptr<SerialDeadman>(
      new SerialDeadman(UniqueFd(sv[0]), pid, std::move(options.device), options.beat_timeout));
}

SerialDeadman::SerialDeadman(UniqueFd socket, pid_t pid, std::string device, std::chrono::milliseconds beat_timeout)
    : socket_(std::move(socket)),
      pid_(pid),
      device_(std::move(device)),
      beat_interval_(std::clamp(beat_timeout / 5, std::chrono::milliseconds(10), std::chrono::milliseconds(100))) {
  beater_ = std::jthread([this](std::stop_token stop) { BeatLoop(stop); });
}

SerialDeadman::~SerialDeadman() {
  beater_.request_stop();
  if (beater_.joinable()) beater_.join();
  socket_.Reset();
  int status = 0;
  while (waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
  }
}

void SerialDeadman::BeatLoop(std::stop_token stop) {
  std::unique_lock<std::mutex> lock(wait_mu_);
  while (!stop.stop_requested()) {
    lock.unlock();
    (void)Send(kBeat);
    lock.lock();
    wait_cv_.wait_for(lock, stop, beat_interval_, [] { return false; });
  }
}

Status SerialDeadman::Send(char kind) {
  BeatMessage m{};
  m.kind = kind;
  m.line_free_ns = line_free_ns_.load();
  const Deadline deadline = DeadlineAfter(std::chrono::seconds(1));
  for (;;) {
    const ssize_t n = send(socket_.get(), &m, sizeof m, MSG_DONTWAIT | MSG_NOSIGNAL);
    if (n == static_cast<ssize_t>(sizeof m)) return Status::Ok();
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
      // A beat may be dropped (the supervisor has older ones to read); an
      // arm or disarm must arrive.
      if (kind == kBeat) return Status::Ok();
      Status w = WaitFd(socket_.get(), POLLOUT, deadline, device_ + ": dead-man");
      if (!w.ok()) return w;
      continue;
    }
    gone_.store(true);
    return UnavailableError(fmt::format("{}: the dead-man supervisor (pid {}) is gone: {}", device_, pid_,
                                        n < 0 ? ErrnoText(errno) : "short send"));
  }
}

void SerialDeadman::Beat(Clock::time_point line_free) {
  const int64_t ns = std::chrono::duration_cast<std::chrono::nanoseconds>(line_free.time_since_epoch()).count();
  int64_t seen = line_free_ns_.load();
  while (seen < ns && !line_free_ns_.compare_exchange_weak(seen, ns)) {
  }
  (void)Send(kBeat);
}

Status SerialDeadman::Arm() {
  SAMARA_RETURN_IF_ERROR(Send(kArm));
  armed_.store(true);
  return Status::Ok();
}

Status SerialDeadman::Disarm() {
  SAMARA_RETURN_IF_ERROR(Send(kDisarm));
  armed_.store(false);
  return Status::Ok();
}

Status SerialDeadman::Healthy() const {
  if (gone_.load()) {
    return UnavailableError(fmt::format("{}: the dead-man supervisor (pid {}) is gone: nothing would switch it off if "
                                        "this process died",
                                        device_, pid_));
  }
  return Status::Ok();
}

}  // namespace samara::io
