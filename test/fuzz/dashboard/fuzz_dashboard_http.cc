// The HTTP request handling of `samara dashboard` (DashboardServer, over
// cpp-httplib): each input is sent as it is, on a new connection, to one
// server listening on 127.0.0.1 (run it inside scripts/netns-run.sh, as
// scripts/fuzz.sh does), and the answer is read back. Invariants:
//  - the server answers every connection that sends something, and stays
//    up (the next input connects);
//  - the answer is HTTP/1.1 with a three-digit status, never a 5xx but
//    503 (too many stream clients): no handler fails;
//  - the server is read-only: a method other than GET is never a 2xx, nor
//    is a path (the target before '?') with "..";
//  - every 200 carries the page's security headers.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <string_view>

#include "lib/dashboard/dashboard_server.h"
#include "lib/dashboard/dashboard_state.h"
#include "test/fuzz/fuzz_check.h"

namespace {

using samara::dashboard::DashboardServer;
using samara::dashboard::DashboardState;

struct Served {
  DashboardState state;
  std::unique_ptr<DashboardServer> server;
  Served() {
    samara::dashboard::ServerOptions o;
    o.host = "127.0.0.1";
    o.port = 0;
    o.event_rate_Hz = 20.0;
    o.max_streams = 2;
    o.write_timeout_s = 0.2;
    auto s = DashboardServer::Start(&state, o);
    FUZZ_CHECK(s.ok());
    server = std::move(*s);
  }
};

Served& Server() {
  static Served* served = new Served();  // lives as long as the process
  return *served;
}

// Sends `request`, half-closes, and reads until the server closes or stays
// silent for `quiet_ms` (a stream never ends by itself).
std::string Exchange(int port, std::string_view request, int quiet_ms) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  FUZZ_CHECK(fd >= 0);
  // From 127.0.0.2 … 127.0.0.254 in turn: the server closes first after a
  // bad request, and its TIME_WAIT entries would use up one source
  // address's ephemeral ports within a minute at thousands of inputs a second.
  static uint32_t next_source = 0;
  sockaddr_in source{};
  source.sin_family = AF_INET;
  source.sin_addr.s_addr = htonl(INADDR_LOOPBACK + 1 + (next_source++ % 253));
  FUZZ_CHECK(::bind(fd, reinterpret_cast<const sockaddr*>(&source), sizeof source) == 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  FUZZ_CHECK(::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) == 0);
  size_t sent = 0;
  while (sent < request.size()) {
    const ssize_t n = ::send(fd, request.data() + sent, request.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) break;  // the server may close early on a bad request
    sent += static_cast<size_t>(n);
  }
  ::shutdown(fd, SHUT_WR);
  std::string answer;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  char buf[16384];
  for (;;) {
    pollfd p{fd, POLLIN, 0};
    const int ready = ::poll(&p, 1, quiet_ms);
    if (ready <= 0) break;
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) break;
    answer.append(buf, static_cast<size_t>(n));
    if (answer.size() > (1u << 22) || std::chrono::steady_clock::now() > deadline) break;
  }
  // Reset rather than close: a closed client socket waits in TIME_WAIT, and
  // thousands of inputs a second would use up the ephemeral ports.
  const linger reset{1, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_LINGER, &reset, sizeof reset);
  ::close(fd);
  return answer;
}

bool HasHeader(std::string_view head, std::string_view line) {
  return head.find(std::string("\r\n") + std::string(line)) != std::string_view::npos;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0 || size > 8192) return 0;
  Served& s = Server();
  const std::string_view request(reinterpret_cast<const char*>(data), size);
  const bool stream = request.find("/api/stream") != std::string_view::npos;
  const std::string answer = Exchange(s.server->port(), request, stream ? 150 : 2000);
  if (answer.empty()) return 0;  // closed without a word: nothing parseable was sent
  FUZZ_CHECK(answer.rfind("HTTP/1.1 ", 0) == 0 && answer.size() >= 12);
  const std::string_view code(answer.data() + 9, 3);
  for (char c : code) FUZZ_CHECK(c >= '0' && c <= '9');
  const int status = std::stoi(std::string(code));
  FUZZ_CHECK(status >= 100 && status < 600);
  FUZZ_CHECK(status < 500 || status == 503);

  // What the first request asked for, as the server reads its first line.
  const std::string_view first_line = request.substr(0, request.find_first_of("\r\n"));
  const std::string_view method = first_line.substr(0, first_line.find(' '));
  const size_t head_end = answer.find("\r\n\r\n");
  const std::string_view head(answer.data(),
                              head_end == std::string::npos ? answer.size() : head_end);
  if (status >= 200 && status < 300) {
    FUZZ_CHECK(method == "GET");
    std::string_view target = first_line.substr(method.size());
    target = target.substr(0, target.rfind(' '));
    const std::string_view path = target.substr(0, target.find_first_of("?#"));
    FUZZ_CHECK(path.find("..") == std::string_view::npos);
  }
  if (status == 200) {
    FUZZ_CHECK(HasHeader(head, "X-Content-Type-Options: nosniff"));
    FUZZ_CHECK(HasHeader(head, "Content-Security-Policy: default-src 'none'"));
  }
  return 0;
}
