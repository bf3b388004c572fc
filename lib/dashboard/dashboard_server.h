// The HTTP side of `samara dashboard` (cpp-httplib): the page and its
// scripts (embedded in the binary at build time, so it works offline),
// /api/state, /api/history and /api/stream (Server-Sent Events).
//
// Read-only by construction: every handler reads a snapshot of a
// DashboardState; only GET is answered (anything else 405), unknown paths
// 404, a path with ".." 400. A ticker thread publishes the state's snapshot
// at the event rate; each stream client has its own thread that waits for
// the next snapshot and writes it, so a client that stops reading blocks
// only its own thread (until the write timeout drops it), never the other
// clients and never the thread that feeds the state.
//
// Bounded against hostile clients: a fixed pool of max_connections worker
// threads (streams included), at most max_pending accepted connections
// waiting for one (more are answered 503 and closed on the accept thread),
// a listen backlog of listen_backlog, and a whole request (line, headers,
// body) due within request_timeout_s of its accept, so a client that
// trickles bytes holds a worker no longer than that. One request per
// connection. A Host header outside the allow-list is answered 421, so a
// page on another origin that rebinds its DNS name to this address cannot
// read the state.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "lib/common/status.h"
#include "lib/dashboard/dashboard_state.h"

namespace samara::dashboard {

struct ServerOptions {
  std::string host = "127.0.0.1";  // loopback unless told otherwise
  int port = 8080;                 // 0 = any free port (see port())
  double event_rate_Hz = 10.0;     // snapshots, and events on each stream, per second
  int max_streams = 32;            // more stream clients are answered 503
  double write_timeout_s = 2.0;    // a client that does not read for this long is dropped
  int max_connections = 64;        // worker threads: connections served at once, streams included
  int max_pending = 64;            // accepted connections waiting for a worker; more get 503
  int listen_backlog = 16;         // the kernel's queue of connections not yet accepted
  double request_timeout_s = 5.0;  // a whole request must arrive within this long of its accept
  // Host header names answered besides the listen address, localhost,
  // 127.0.0.1 and [::1] (each with the port); e.g. the rig PC's name when
  // listening on 0.0.0.0.
  std::vector<std::string> allowed_hosts;
};

struct ServerStats {
  uint64_t requests = 0;
  uint64_t streams_opened = 0;
  uint64_t streams_refused = 0;  // 503: max_streams reached
  uint64_t streams_dropped = 0;  // a write failed: the client left or stopped reading
  uint64_t events_sent = 0;
  int streams_active = 0;
  uint64_t connections_refused = 0;  // 503 on accept: every worker busy and the queue full
  uint64_t requests_timed_out = 0;   // dropped: the request did not arrive within request_timeout_s
  uint64_t hosts_refused = 0;        // 421: Host not in the allow-list
};

// "HOST:PORT" (IPv4, a name, or [IPv6]) → host and port; port 0..65535.
Result<std::pair<std::string, int>> ParseListenAddress(const std::string& text);
// 127.0.0.0/8, ::1 and "localhost".
bool IsLoopbackHost(const std::string& host);
// The Host header values a server on host:port answers (lower case): each
// of host, localhost, 127.0.0.1, [::1] and `extra` with ":port" (and bare
// when the port is 80).
std::vector<std::string> AllowedHostHeaders(const std::string& host, int port,
                                            const std::vector<std::string>& extra);

class DashboardServer {
 public:
  // Binds (an error names the address when it cannot), starts the ticker
  // and the listener. The state outlives the server.
  static Result<std::unique_ptr<DashboardServer>> Start(DashboardState* state,
                                                        const ServerOptions& options);
  ~DashboardServer();
  DashboardServer(const DashboardServer&) = delete;
  DashboardServer& operator=(const DashboardServer&) = delete;

  // Ends every stream, stops listening and joins every thread; idempotent.
  void Stop();
  const std::string& host() const { return options_.host; }
  int port() const { return port_; }
  // "http://127.0.0.1:8080/" (brackets around an IPv6 host).
  std::string url() const;
  ServerStats stats() const;

 private:
  struct Impl;
  explicit DashboardServer(const ServerOptions& options);
  ServerOptions options_;
  int port_ = 0;
  std::unique_ptr<Impl> impl_;
};

}  // namespace samara::dashboard
