// The dashboard's HTTP server on 127.0.0.1 with an in-process state: the
// page and its scripts are served from the binary, only GET is answered,
// no path leaves the asset table, the stream keeps its rate for many
// clients, and a client that stops reading stalls neither the others nor
// the thread that feeds the state.
#include "lib/dashboard/dashboard_server.h"

#include <arpa/inet.h>
#include <errno.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <sstream>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <httplib.h>
#include <nlohmann/json.hpp>

#include "samara/force_torque_t.hpp"

namespace samara::dashboard {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;

int64_t Now() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct Fixture {
  explicit Fixture(ServerOptions o = {}) {
    o.host = "127.0.0.1";
    o.port = 0;
    auto s = DashboardServer::Start(&state, o);
    EXPECT_TRUE(s.ok()) << s.status().ToString();
    if (s.ok()) server = std::move(*s);
  }
  httplib::Client Client() const {
    httplib::Client c("127.0.0.1", server->port());
    c.set_read_timeout(10s);
    return c;
  }
  DashboardState state;
  std::unique_ptr<DashboardServer> server;
};

// The Host header a browser on this machine sends.
std::string HostHeader(int port) { return "Host: 127.0.0.1:" + std::to_string(port) + "\r\n"; }

// One request written byte for byte (no client-side path normalization).
std::string Raw(int port, const std::string& request) {
  int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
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

// Events read from /api/stream for `seconds`, with their JSON; `rate_hz`
// gets the event rate from the first event on (connecting is not counted).
std::vector<json> ReadStream(int port, double seconds, int* status = nullptr,
                             double* rate_hz = nullptr) {
  httplib::Client c("127.0.0.1", port);
  c.set_read_timeout(10s);
  std::vector<json> events;
  std::string pending;
  std::chrono::steady_clock::time_point first, last;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  auto res = c.Get("/api/stream", [&](const char* data, size_t n) {
    pending.append(data, n);
    for (size_t k; (k = pending.find("\n\n")) != std::string::npos;) {
      const std::string event = pending.substr(0, k);
      pending.erase(0, k + 2);
      const size_t d = event.find("data: ");
      if (d != std::string::npos) {
        events.push_back(json::parse(event.substr(d + 6), nullptr, false));
        const auto now = std::chrono::steady_clock::now();
        if (events.size() == 1) first = now;
        last = now;
      }
    }
    return std::chrono::steady_clock::now() < end;
  });
  if (rate_hz != nullptr) {
    const double span = std::chrono::duration<double>(last - first).count();
    *rate_hz = events.size() > 1 && span > 0 ? (events.size() - 1) / span : 0.0;
  }
  if (status != nullptr)
    *status = res ? res->status : (res.error() == httplib::Error::Canceled ? 200 : -1);
  return events;
}

samara::force_torque_t Ft(int32_t seq, int64_t utime) {
  samara::force_torque_t m{};
  m.utime = m.receive_utime = utime;
  m.sequence = seq;
  m.force[2] = 1.0;
  m.num_gauges = 0;
  return m;
}

TEST(DashboardServer, ServesThePageAndItsScriptsFromTheBinary) {
  Fixture f;
  auto c = f.Client();
  auto page = c.Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_EQ(page->get_header_value("Content-Type"), "text/html; charset=utf-8");
  EXPECT_NE(page->body.find("<canvas id=\"c-rate\">"), std::string::npos);
  EXPECT_NE(page->get_header_value("Content-Security-Policy").find("default-src 'none'"),
            std::string::npos);
  EXPECT_EQ(page->get_header_value("X-Content-Type-Options"), "nosniff");
  auto chart = c.Get("/assets/chart.umd.min.js");
  ASSERT_TRUE(chart);
  EXPECT_EQ(chart->status, 200);
  EXPECT_EQ(chart->body, ReadFile(SAMARA_CHARTJS_FILE));  // Debian's Chart.js, byte for byte
  auto js = c.Get("/assets/dashboard.js");
  ASSERT_TRUE(js);
  EXPECT_EQ(js->status, 200);
  EXPECT_NE(js->body.find("EventSource('/api/stream')"), std::string::npos);
  EXPECT_EQ(c.Get("/assets/dashboard.css")->status, 200);
  // Works offline: our page and script load nothing from elsewhere.
  for (const std::string* body : {&page->body, &js->body}) {
    EXPECT_EQ(body->find("http://"), std::string::npos);
    EXPECT_EQ(body->find("https://"), std::string::npos);
    EXPECT_EQ(body->find("//cdn"), std::string::npos);
  }
}

TEST(DashboardServer, StateIsTheLatestSnapshotAsJson) {
  Fixture f;
  for (int k = 0; k < 50; ++k) f.state.OnMessage("SAMARA_FT", Ft(k, Now()), Now());
  auto c = f.Client();
  json j;
  for (int tries = 0; tries < 100; ++tries) {  // the ticker publishes every 100 ms
    auto r = c.Get("/api/state");
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 200);
    EXPECT_EQ(r->get_header_value("Content-Type"), "application/json");
    j = json::parse(r->body);
    // A tick may have caught the feed midway: wait for one after all 50.
    if (j["channels"].contains("SAMARA_FT") && j["channels"]["SAMARA_FT"]["count"] == 50) break;
    std::this_thread::sleep_for(20ms);
  }
  EXPECT_EQ(j["channels"]["SAMARA_FT"]["count"], 50);
  EXPECT_EQ(j["force_N"][2], 1.0);
  auto h = c.Get("/api/history");
  ASSERT_TRUE(h);
  EXPECT_EQ(h->status, 200);
  EXPECT_TRUE(json::parse(h->body)["series"]["bin"].is_array());
}

TEST(DashboardServer, OnlyGetIsAnswered) {
  Fixture f;
  auto c = f.Client();
  for (const char* path : {"/", "/api/state", "/api/stream", "/api/history", "/nope"}) {
    std::vector<httplib::Result> results;
    results.push_back(c.Post(path, "rate=1", "text/plain"));
    results.push_back(c.Put(path, "rate=1", "text/plain"));
    results.push_back(c.Patch(path, "rate=1", "text/plain"));
    results.push_back(c.Delete(path));
    results.push_back(c.Options(path));
    results.push_back(c.Head(path));
    for (auto& r : results) {
      ASSERT_TRUE(r) << path;
      EXPECT_EQ(r->status, 405) << path;
      EXPECT_EQ(r->get_header_value("Allow"), "GET") << path;
    }
  }
  const std::string trace =
      Raw(f.server->port(), "TRACE / HTTP/1.1\r\n" + HostHeader(f.server->port()) +
                                "Connection: close\r\n\r\n");
  EXPECT_EQ(trace.rfind("HTTP/1.1 405", 0), 0u) << trace;
}

TEST(DashboardServer, UnknownPathsAre404) {
  Fixture f;
  auto c = f.Client();
  for (const char* path :
       {"/nope", "/api", "/api/", "/api/state/x", "/api/command", "/assets/", "/assets/nope.js",
        "/index.htm", "/assets/dashboard.js.map", "/etc/passwd"}) {
    auto r = c.Get(path);
    ASSERT_TRUE(r) << path;
    EXPECT_EQ(r->status, 404) << path;
  }
  EXPECT_EQ(c.Get("/index.html")->status, 200);
}

TEST(DashboardServer, PathTraversalIsRefused) {
  Fixture f;
  for (const char* path :
       {"/assets/../../etc/passwd", "/../../../../etc/passwd", "/%2e%2e/%2e%2e/etc/passwd",
        "/assets/..%2f..%2fetc%2fpasswd", "/assets/%2E%2E/%2E%2E/etc/passwd",
        "/..\\..\\etc\\passwd", "//etc/passwd", "/assets/%2e%2e/dashboard.js",
        "/assets/chart.umd.min.js%00.html"}) {
    const std::string r =
        Raw(f.server->port(),
            std::string("GET ") + path + " HTTP/1.1\r\n" + HostHeader(f.server->port()) +
                "Connection: close\r\n\r\n");
    ASSERT_FALSE(r.empty()) << path;
    const bool refused = r.rfind("HTTP/1.1 400", 0) == 0 || r.rfind("HTTP/1.1 404", 0) == 0;
    EXPECT_TRUE(refused) << path << ": " << r.substr(0, 80);
    EXPECT_EQ(r.find("root:"), std::string::npos) << path;
  }
}

TEST(DashboardServer, TheStreamDeliversAtLeastFiveEventsASecond) {
  Fixture f;
  std::atomic<bool> done{false};
  std::thread feeder([&] {
    for (int k = 0; !done; ++k) {
      f.state.OnMessage("SAMARA_FT", Ft(k, Now()), Now());
      std::this_thread::sleep_for(1ms);
    }
  });
  double rate = 0;
  std::vector<json> events = ReadStream(f.server->port(), 3.0, nullptr, &rate);
  done = true;
  feeder.join();
  EXPECT_GE(rate, 5.0) << events.size() << " events";
  EXPECT_GE(events.size(), 10u);
  for (size_t k = 0; k < events.size(); ++k) {
    ASSERT_TRUE(events[k].is_object()) << k;
    EXPECT_TRUE(events[k].contains("channels"));
    EXPECT_TRUE(events[k].contains("series"));
    if (k > 0)
      EXPECT_GT(events[k]["version"].get<uint64_t>(), events[k - 1]["version"].get<uint64_t>());
  }
  ASSERT_FALSE(events.empty());
  EXPECT_GT(events.back()["channels"]["SAMARA_FT"]["count"].get<int>(), 0);
}

TEST(DashboardServer, ManyClientsAtOnce) {
  ServerOptions o;
  o.max_streams = 32;
  Fixture f(o);
  constexpr int kStreams = 24, kPollers = 4;
  std::vector<size_t> counts(kStreams, 0);
  std::vector<double> rates(kStreams, 0.0);
  std::atomic<int> polls_ok{0};
  std::vector<std::thread> threads;
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < kStreams; ++k) {
    threads.emplace_back(
        [&, k] { counts[k] = ReadStream(f.server->port(), 3.0, nullptr, &rates[k]).size(); });
  }
  for (int k = 0; k < kPollers; ++k) {
    threads.emplace_back([&] {
      auto c = f.Client();
      for (int i = 0; i < 20; ++i) {
        auto r = c.Get("/api/state");
        if (r && r->status == 200 && json::parse(r->body, nullptr, false).is_object()) ++polls_ok;
      }
    });
  }
  for (auto& t : threads) t.join();
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (int k = 0; k < kStreams; ++k) {
    EXPECT_GE(counts[k], 8u) << "stream " << k << " over " << s << " s";
    EXPECT_GE(rates[k], 5.0) << "stream " << k << ": " << counts[k] << " events";
  }
  EXPECT_EQ(polls_ok, kPollers * 20);
}

TEST(DashboardServer, StreamsBeyondTheLimitAre503) {
  ServerOptions o;
  o.max_streams = 2;
  Fixture f(o);
  std::vector<std::thread> open;
  for (int k = 0; k < 2; ++k) open.emplace_back([&] { ReadStream(f.server->port(), 3.0); });
  for (int tries = 0; tries < 200 && f.server->stats().streams_active < 2; ++tries)
    std::this_thread::sleep_for(10ms);
  ASSERT_EQ(f.server->stats().streams_active, 2);
  auto r = f.Client().Get("/api/stream");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 503);
  EXPECT_EQ(r->get_header_value("Retry-After"), "5");
  for (auto& t : open) t.join();
  EXPECT_EQ(f.server->stats().streams_refused, 1u);
  // The pages and the state are still served while streams are full.
  EXPECT_EQ(f.Client().Get("/api/state")->status, 200);
}

TEST(DashboardServer, AClientThatStopsReadingStallsNeitherTheOthersNorTheFeed) {
  ServerOptions o;
  o.write_timeout_s = 1.0;
  Fixture f(o);
  // The feeding thread: as fast as it can, stamping a simulated clock that
  // runs 20× faster than the wall, so every event carries many plot bins.
  std::atomic<bool> done{false};
  std::atomic<uint64_t> fed{0};
  const int64_t start = Now();
  std::thread feeder([&] {
    for (int32_t k = 0; !done; ++k) {
      const int64_t wall = Now();
      f.state.OnMessage("SAMARA_FT", Ft(k, start + 20 * (wall - start)), wall);
      ++fed;
      if (k % 64 == 0) std::this_thread::sleep_for(1ms);
    }
  });
  // Three clients ask for the stream and never read a byte.
  std::vector<int> stalled;
  for (int k = 0; k < 3; ++k) {
    int fd = socket(AF_INET, SOCK_STREAM, 0);
    int small = 4096;
    setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<uint16_t>(f.server->port()));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ASSERT_EQ(connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    const std::string req =
        "GET /api/stream HTTP/1.1\r\n" + HostHeader(f.server->port()) + "\r\n";
    ASSERT_EQ(write(fd, req.data(), req.size()), static_cast<ssize_t>(req.size()));
    stalled.push_back(fd);
  }
  // Meanwhile a reading client keeps its rate, and the feed its pace.
  const uint64_t fed_before = fed;
  double rate = 0;
  std::vector<json> events = ReadStream(f.server->port(), 4.0, nullptr, &rate);
  EXPECT_GE(rate, 5.0) << events.size() << " events";
  EXPECT_GE(events.size(), 15u);
  EXPECT_GT(fed - fed_before, 1000u);
  // The stalled clients are dropped once their buffers fill and a write
  // times out; their threads return to the pool.
  const auto deadline = std::chrono::steady_clock::now() + 90s;
  while (f.server->stats().streams_dropped < 3 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(100ms);
  }
  EXPECT_GE(f.server->stats().streams_dropped, 3u);
  EXPECT_EQ(f.server->stats().streams_active, 0);
  done = true;
  feeder.join();
  // Nothing the feeder gave was lost to the stalls.
  f.state.Update(Now());
  json j = json::parse(f.state.Latest()->json);
  EXPECT_EQ(j["channels"]["SAMARA_FT"]["count"].get<uint64_t>(), fed.load());
  EXPECT_EQ(j["channels"]["SAMARA_FT"]["lost"], 0);
  for (int fd : stalled) close(fd);
  // And a new client is served at once.
  EXPECT_GE(ReadStream(f.server->port(), 1.0).size(), 5u);
}

TEST(DashboardServer, StopEndsOpenStreamsPromptly) {
  Fixture f;
  std::thread reader([&] { ReadStream(f.server->port(), 60.0); });
  for (int tries = 0; tries < 200 && f.server->stats().streams_active < 1; ++tries)
    std::this_thread::sleep_for(10ms);
  const auto t0 = std::chrono::steady_clock::now();
  f.server->Stop();
  reader.join();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 10s);
  f.server->Stop();  // idempotent
}

// A Stop() right after Start() (a campaign refused at once) returns: the
// listen loop has begun before Start does, so httplib's stop() reaches it.
// Before, a loop that began after stop() never ended and Stop() joined
// forever (seen under load as a test timeout). 100 tries, each bounded.
TEST(DashboardServer, StopRightAfterStartReturns) {
  for (int k = 0; k < 100; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    {
      Fixture f;
      ASSERT_NE(f.server, nullptr);
      f.server->Stop();
    }
    ASSERT_LT(std::chrono::steady_clock::now() - t0, 10s) << "try " << k;
  }
}

// DNS rebinding: a page on evil.example whose name now resolves to
// 127.0.0.1 sends "Host: evil.example:PORT". Only the names the server
// listens as are answered.
TEST(DashboardServer, AHostOutsideTheAllowListIs421) {
  Fixture f;
  const int port = f.server->port();
  const auto get = [&](const std::string& host_line) {
    return Raw(port, "GET /api/state HTTP/1.1\r\n" + host_line + "Connection: close\r\n\r\n");
  };
  for (const std::string host : {"127.0.0.1", "localhost", "LocalHost", "[::1]"}) {
    EXPECT_EQ(get("Host: " + host + ":" + std::to_string(port) + "\r\n").rfind("HTTP/1.1 200", 0),
              0u)
        << host;
  }
  for (const std::string& line :
       {"Host: evil.example:" + std::to_string(port) + "\r\n", std::string("Host: evil.example\r\n"),
        "Host: 127.0.0.1:" + std::to_string(port + 1) + "\r\n", std::string("Host: 127.0.0.1\r\n"),
        "Host: 127.0.0.1.evil.example:" + std::to_string(port) + "\r\n", std::string()}) {
    const std::string r = get(line);
    EXPECT_EQ(r.rfind("HTTP/1.1 421", 0), 0u) << line << ": " << r.substr(0, 60);
    EXPECT_EQ(r.find("\"channels\""), std::string::npos) << line;
  }
  // The stream and the page are refused alike.
  const std::string stream =
      Raw(port, "GET /api/stream HTTP/1.1\r\nHost: evil.example\r\nConnection: close\r\n\r\n");
  EXPECT_EQ(stream.rfind("HTTP/1.1 421", 0), 0u) << stream.substr(0, 60);
  EXPECT_EQ(f.server->stats().hosts_refused, 7u);
  EXPECT_EQ(f.server->stats().streams_opened, 0u);

  ServerOptions o;
  o.allowed_hosts = {"rig-pc", "::2"};
  Fixture named(o);
  const int named_port = named.server->port();
  for (const std::string host : {"rig-pc", "[::2]"}) {
    EXPECT_EQ(Raw(named_port, "GET /api/state HTTP/1.1\r\nHost: " + host + ":" +
                                  std::to_string(named_port) + "\r\nConnection: close\r\n\r\n")
                  .rfind("HTTP/1.1 200", 0),
              0u)
        << host;
  }
  EXPECT_EQ(AllowedHostHeaders("Rig-PC", 80, {}),
            (std::vector<std::string>{"127.0.0.1", "127.0.0.1:80", "[::1]", "[::1]:80", "localhost",
                                      "localhost:80", "rig-pc", "rig-pc:80"}));
}

int ConnectLoopback(int port) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  timeval tv{10, 0};
  setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    close(fd);
    return -1;
  }
  return fd;
}

// Slowloris: clients that send a request a byte at a time (each byte well
// within any per-read timeout) or nothing at all. Every one is dropped
// within the request deadline or refused at once beyond the queue, and a
// well-behaved client is served meanwhile.
TEST(DashboardServer, SlowClientsAreDroppedAndAWellBehavedOneIsServed) {
  ServerOptions o;
  o.max_streams = 4;
  o.max_connections = 8;
  o.max_pending = 8;
  o.request_timeout_s = 1.0;
  Fixture f(o);
  const int port = f.server->port();
  constexpr int kSlow = 60;
  std::vector<int> fds;
  for (int k = 0; k < kSlow; ++k) {
    const int fd = ConnectLoopback(port);
    ASSERT_GE(fd, 0) << k;
    fds.push_back(fd);
  }
  const std::string request = "GET /api/state HTTP/1.1\r\n" + HostHeader(port) + "\r\n";
  std::vector<bool> closed(kSlow, false);
  std::vector<size_t> sent(kSlow, 0);
  int open = kSlow;
  const auto end = std::chrono::steady_clock::now() + 60s;
  while (open > 0 && std::chrono::steady_clock::now() < end) {
    for (int k = 0; k < kSlow; ++k) {
      if (closed[k]) continue;
      char buf[512];
      const ssize_t got = recv(fds[k], buf, sizeof buf, MSG_DONTWAIT);
      const bool gone = got == 0 || (got < 0 && errno != EAGAIN && errno != EWOULDBLOCK);
      // Half of them trickle their request (never its end), half stay silent.
      if (!gone && k % 2 == 0 && sent[k] + 1 < request.size()) {
        if (send(fds[k], request.data() + sent[k], 1, MSG_NOSIGNAL | MSG_DONTWAIT) == 1) ++sent[k];
      }
      if (gone || got > 0) {
        closed[k] = true;
        --open;
      }
    }
    std::this_thread::sleep_for(100ms);
  }
  EXPECT_EQ(open, 0) << "slow clients the server kept";
  for (int fd : fds) close(fd);
  const ServerStats s = f.server->stats();
  EXPECT_GE(s.requests_timed_out, 1u);
  EXPECT_GE(s.connections_refused, 1u);
  EXPECT_EQ(s.requests_timed_out + s.connections_refused, static_cast<uint64_t>(kSlow));
  auto r = f.Client().Get("/api/state");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
}

TEST(DashboardServer, LimitsThatCannotWorkAreRefused) {
  DashboardState state;
  ServerOptions o;
  o.port = 0;
  o.max_streams = 32;
  o.max_connections = 32;
  EXPECT_FALSE(DashboardServer::Start(&state, o).ok());
  o.max_connections = 64;
  o.request_timeout_s = 0;
  EXPECT_FALSE(DashboardServer::Start(&state, o).ok());
  o.request_timeout_s = 5;
  o.listen_backlog = 0;
  EXPECT_FALSE(DashboardServer::Start(&state, o).ok());
}

TEST(DashboardServer, ListenAddresses) {
  EXPECT_EQ(ServerOptions{}.host, "127.0.0.1");  // loopback unless told otherwise
  EXPECT_EQ(ServerOptions{}.port, 8080);
  auto a = ParseListenAddress("127.0.0.1:8080");
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a->first, "127.0.0.1");
  EXPECT_EQ(a->second, 8080);
  auto v6 = ParseListenAddress("[::1]:9000");
  ASSERT_TRUE(v6.ok());
  EXPECT_EQ(v6->first, "::1");
  EXPECT_EQ(v6->second, 9000);
  EXPECT_TRUE(ParseListenAddress("localhost:0").ok());
  EXPECT_TRUE(ParseListenAddress("0.0.0.0:8080").ok());
  for (const char* bad : {"8080", "host:", ":80", "127.0.0.1:99999", "127.0.0.1:-1", "a:b:c",
                          "[::1]9000", "[::1]:", "127.0.0.1:80x", ""}) {
    EXPECT_FALSE(ParseListenAddress(bad).ok()) << bad;
  }
  EXPECT_TRUE(IsLoopbackHost("127.0.0.1"));
  EXPECT_TRUE(IsLoopbackHost("127.1.2.3"));
  EXPECT_TRUE(IsLoopbackHost("::1"));
  EXPECT_TRUE(IsLoopbackHost("localhost"));
  EXPECT_FALSE(IsLoopbackHost("0.0.0.0"));
  EXPECT_FALSE(IsLoopbackHost("::"));
}

TEST(DashboardServer, APortInUseIsAClearError) {
  Fixture f;
  DashboardState other;
  ServerOptions o;
  o.port = f.server->port();
  auto second = DashboardServer::Start(&other, o);
  ASSERT_FALSE(second.ok());
  EXPECT_NE(second.status().message().find("cannot listen on 127.0.0.1:" + std::to_string(o.port)),
            std::string::npos)
      << second.status().message();
  EXPECT_EQ(f.server->url(), "http://127.0.0.1:" + std::to_string(f.server->port()) + "/");
}

}  // namespace
}  // namespace samara::dashboard
