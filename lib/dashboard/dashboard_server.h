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
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <utility>

#include "lib/common/status.h"
#include "lib/dashboard/dashboard_state.h"

namespace samara::dashboard {

struct ServerOptions {
  std::string host = "127.0.0.1";  // loopback unless told otherwise
  int port = 8080;                 // 0 = any free port (see port())
  double event_rate_Hz = 10.0;     // snapshots, and events on each stream, per second
  int max_streams = 32;            // more stream clients are answered 503
  double write_timeout_s = 2.0;    // a client that does not read for this long is dropped
};

struct ServerStats {
  uint64_t requests = 0;
  uint64_t streams_opened = 0;
  uint64_t streams_refused = 0;  // 503: max_streams reached
  uint64_t streams_dropped = 0;  // a write failed: the client left or stopped reading
  uint64_t events_sent = 0;
  int streams_active = 0;
};

// "HOST:PORT" (IPv4, a name, or [IPv6]) → host and port; port 0..65535.
Result<std::pair<std::string, int>> ParseListenAddress(const std::string& text);
// 127.0.0.0/8, ::1 and "localhost".
bool IsLoopbackHost(const std::string& host);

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
