// Helpers of the `samara dashboard` end-to-end tests: the dashboard and
// `samara drive` as child processes on a host-only LCM URL, an LCM listener
// that keeps what drive published, and HTTP/SSE clients.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <httplib.h>
#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>

#include "lcmtypes/channels.h"
#include "samara/force_torque_t.hpp"
#include "samara/run_marker_t.hpp"
#include "samara/session_info_t.hpp"
#include "samara/turntable_state_t.hpp"
#include "test/lib/logio/test_util.h"

namespace samara::dashboard::testing {

using nlohmann::json;
using samara::logio::testing::Child;
using samara::logio::testing::ReadText;
namespace fs = std::filesystem;

inline bool WaitFor(const std::function<bool()>& ready, double seconds) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!ready()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return true;
}

inline std::string SimWingPath() {
  return std::string(SAMARA_DATASETS_DIR) + "/rigs/sim_wing.toml";
}

// `samara dashboard` as the operator starts it; port() is read from its
// "serving http://HOST:PORT/" line.
class DashboardProcess {
 public:
  DashboardProcess(const fs::path& dir, const std::string& tag, std::vector<std::string> args)
      : err_(dir / (tag + ".err")), out_(dir / (tag + ".out")) {
    std::vector<std::string> argv = {SAMARA_CLI_PATH, "dashboard", "--status-s", "0"};
    argv.insert(argv.end(), args.begin(), args.end());
    child_ = std::make_unique<Child>(argv, out_.string(), err_.string());
    static const std::regex kServing(R"(serving http://(\[[^\]]+\]|[^:/]+):(\d+)/)");
    WaitFor(
        [&] {
          std::smatch m;
          const std::string e = ReadText(err_);
          if (!std::regex_search(e, m, kServing)) return false;
          host_ = m[1];
          port_ = std::stoi(m[2]);
          return true;
        },
        20);
  }
  int port() const { return port_; }
  const std::string& host() const { return host_; }
  std::string err() const { return ReadText(err_); }
  std::string out() const { return ReadText(out_); }
  int Stop(int sig = SIGINT) {
    child_->Signal(sig);
    return child_->Wait();
  }
  httplib::Client Client() const {
    httplib::Client c("127.0.0.1", port_);
    c.set_read_timeout(std::chrono::seconds(10));
    return c;
  }
  json State() const {
    auto r = Client().Get("/api/state");
    return r && r->status == 200 ? json::parse(r->body, nullptr, false) : json();
  }

 private:
  fs::path err_, out_;
  std::unique_ptr<Child> child_;
  std::string host_;
  int port_ = 0;
};

// A udpm:// URL with the 8 MiB socket buffer `samara log` and the dashboard
// use, so a listener in a busy test process keeps up with 10k messages/s.
inline std::string WithBigReceiveBuffer(const std::string& url) {
  if (url.rfind("udpm://", 0) != 0 || url.find("recv_buf_size=") != std::string::npos) return url;
  return url + (url.find('?') == std::string::npos ? "?" : "&") + "recv_buf_size=8388608";
}

// Keeps what the rig published, as the dashboard should have seen it.
class Listener {
 public:
  explicit Listener(const std::string& url) : lcm_(WithBigReceiveBuffer(url)) {
    Sub<samara::force_torque_t>(channels::kForceTorque, &Listener::OnFt);
    Sub<samara::turntable_state_t>(channels::kTurntableState, &Listener::OnTt);
    Sub<samara::run_marker_t>(channels::kRunMarker, &Listener::OnMarker);
    Sub<samara::session_info_t>(channels::kSession, &Listener::OnSession);
    thread_ = std::thread([this] {
      while (!done_) lcm_.handleTimeout(20);
      while (lcm_.handleTimeout(50) > 0) {
      }
    });
  }
  ~Listener() { Finish(); }
  void Finish() {
    done_ = true;
    if (thread_.joinable()) thread_.join();
  }
  bool good() { return lcm_.good(); }
  lcm::LCM& lcm() { return lcm_; }

  std::mutex mu;
  std::vector<samara::force_torque_t> ft;
  std::vector<samara::turntable_state_t> tt;
  std::vector<samara::run_marker_t> markers;
  std::vector<int64_t> marker_receive_us;
  std::vector<samara::session_info_t> sessions;

 private:
  template <typename Msg>
  static void Thunk(const lcm::ReceiveBuffer*, const std::string&, const Msg* m,
                    std::pair<Listener*, void (Listener::*)(const Msg&)>* h) {
    (h->first->*(h->second))(*m);
  }
  template <typename Msg>
  void Sub(const char* channel, void (Listener::*fn)(const Msg&)) {
    auto* h = new std::pair<Listener*, void (Listener::*)(const Msg&)>(this, fn);
    holders_.emplace_back(h, [](void* p) { delete static_cast<decltype(h)>(p); });
    lcm_.subscribeFunction(channel, &Thunk<Msg>, h)->setQueueCapacity(1 << 20);
  }
  void OnFt(const samara::force_torque_t& m) {
    std::lock_guard<std::mutex> l(mu);
    ft.push_back(m);
  }
  void OnTt(const samara::turntable_state_t& m) {
    std::lock_guard<std::mutex> l(mu);
    tt.push_back(m);
  }
  void OnMarker(const samara::run_marker_t& m) {
    std::lock_guard<std::mutex> l(mu);
    markers.push_back(m);
    marker_receive_us.push_back(std::chrono::duration_cast<std::chrono::microseconds>(
                                    std::chrono::steady_clock::now().time_since_epoch())
                                    .count());
  }
  void OnSession(const samara::session_info_t& m) {
    std::lock_guard<std::mutex> l(mu);
    sessions.push_back(m);
  }

  lcm::LCM lcm_;
  std::vector<std::unique_ptr<void, void (*)(void*)>> holders_;
  std::atomic<bool> done_{false};
  std::thread thread_;
};

// Events of /api/stream for `seconds`; rate_hz from the first event on.
inline std::vector<json> ReadStream(int port, double seconds, double* rate_hz = nullptr) {
  httplib::Client c("127.0.0.1", port);
  c.set_read_timeout(std::chrono::seconds(10));
  std::vector<json> events;
  std::string pending;
  std::chrono::steady_clock::time_point first, last;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  c.Get("/api/stream", [&](const char* data, size_t n) {
    pending.append(data, n);
    for (size_t k; (k = pending.find("\n\n")) != std::string::npos;) {
      const std::string event = pending.substr(0, k);
      pending.erase(0, k + 2);
      const size_t d = event.find("data: ");
      if (d == std::string::npos) continue;
      events.push_back(json::parse(event.substr(d + 6), nullptr, false));
      last = std::chrono::steady_clock::now();
      if (events.size() == 1) first = last;
    }
    return std::chrono::steady_clock::now() < end;
  });
  if (rate_hz != nullptr) {
    const double span = std::chrono::duration<double>(last - first).count();
    *rate_hz = events.size() > 1 && span > 0 ? (events.size() - 1) / span : 0.0;
  }
  return events;
}

// A client that asks for the stream and never reads (a tiny receive buffer
// so the server's writes block soon).
inline int StalledStreamClient(int port) {
  int fd = socket(AF_INET, SOCK_STREAM, 0);
  int small = 4096;
  setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    close(fd);
    return -1;
  }
  const std::string req =
      "GET /api/stream HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) + "\r\n\r\n";
  (void)!write(fd, req.data(), req.size());
  return fd;
}

// One request written byte for byte; the whole response.
inline std::string RawRequest(const std::string& host, int port, const std::string& request) {
  int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  inet_pton(AF_INET, host.c_str(), &a.sin_addr);
  if (connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    close(fd);
    return "";
  }
  (void)!write(fd, request.data(), request.size());
  timeval tv{5, 0};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  std::string out;
  char buf[4096];
  for (ssize_t n; (n = read(fd, buf, sizeof buf)) > 0;) out.append(buf, static_cast<size_t>(n));
  close(fd);
  return out;
}

}  // namespace samara::dashboard::testing
