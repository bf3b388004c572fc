#include "lib/dashboard/dashboard_server.h"

#include <sys/socket.h>

#include <charconv>
#include <chrono>
#include <condition_variable>
#include <mutex>

#include <fmt/format.h>
#include <httplib.h>

#include "lib/dashboard/web_assets.h"

namespace samara::dashboard {
namespace {

int64_t NowUtime() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// The page may load only what samara serves: no CDN, no inline script.
constexpr char kSecurityPolicy[] =
    "default-src 'none'; script-src 'self'; style-src 'self'; img-src 'self' data:; "
    "connect-src 'self'; base-uri 'none'; form-action 'none'; frame-ancestors 'none'";

void SetCommonHeaders(httplib::Response& res) {
  res.set_header("X-Content-Type-Options", "nosniff");
  res.set_header("Content-Security-Policy", kSecurityPolicy);
  res.set_header("Referrer-Policy", "no-referrer");
}

}  // namespace

Result<std::pair<std::string, int>> ParseListenAddress(const std::string& text) {
  std::string host;
  std::string port_text;
  if (!text.empty() && text.front() == '[') {
    const size_t close = text.find(']');
    if (close == std::string::npos || close + 1 >= text.size() || text[close + 1] != ':') {
      return InvalidArgumentError("'" + text + "': expected [IPv6]:PORT");
    }
    host = text.substr(1, close - 1);
    port_text = text.substr(close + 2);
  } else {
    const size_t colon = text.rfind(':');
    if (colon == std::string::npos || text.find(':') != colon) {
      return InvalidArgumentError("'" + text + "': expected HOST:PORT, e.g. 127.0.0.1:8080");
    }
    host = text.substr(0, colon);
    port_text = text.substr(colon + 1);
  }
  int port = -1;
  const auto [end, ec] =
      std::from_chars(port_text.data(), port_text.data() + port_text.size(), port);
  if (host.empty() || ec != std::errc() || end != port_text.data() + port_text.size() || port < 0 ||
      port > 65535) {
    return InvalidArgumentError("'" + text + "': expected HOST:PORT with a port in 0..65535");
  }
  return std::make_pair(host, port);
}

bool IsLoopbackHost(const std::string& host) {
  return host == "localhost" || host == "::1" || host.rfind("127.", 0) == 0;
}

struct DashboardServer::Impl {
  DashboardState* state = nullptr;
  ServerOptions options;
  httplib::Server http;
  std::thread listen_thread, ticker_thread;
  std::atomic<bool> stopping{false};
  std::mutex ticker_mu;
  std::condition_variable ticker_cv;

  std::atomic<uint64_t> requests{0}, streams_opened{0}, streams_refused{0}, streams_dropped{0},
      events_sent{0};
  std::atomic<int> streams_active{0};

  void Ticker() {
    const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(1.0 / options.event_rate_Hz));
    auto next = std::chrono::steady_clock::now();
    std::unique_lock<std::mutex> lock(ticker_mu);
    while (!stopping) {
      lock.unlock();
      state->Update(NowUtime());
      lock.lock();
      next += period;
      const auto now = std::chrono::steady_clock::now();
      if (next < now) next = now;  // after a stall, no burst of catch-up snapshots
      ticker_cv.wait_until(lock, next, [&] { return stopping.load(); });
    }
  }

  void Routes() {
    http.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
      ++requests;
      SetCommonHeaders(res);
      if (req.method != "GET") {
        res.status = 405;
        res.set_header("Allow", "GET");
        res.set_content("405 method not allowed: this server is read-only (GET only)\n",
                        "text/plain; charset=utf-8");
        return httplib::Server::HandlerResponse::Handled;
      }
      // req.path is percent-decoded: "%2e%2e" arrives here as "..".
      if (req.path.find("..") != std::string::npos || req.path.find('\\') != std::string::npos ||
          req.path.find('\0') != std::string::npos) {
        res.status = 400;
        res.set_content("400 bad path\n", "text/plain; charset=utf-8");
        return httplib::Server::HandlerResponse::Handled;
      }
      return httplib::Server::HandlerResponse::Unhandled;
    });
    http.set_error_handler([](const httplib::Request&, httplib::Response& res) {
      if (res.body.empty()) {
        res.set_content(
            fmt::format("{} {}\n", res.status, res.status == 404 ? "not found" : "error"),
            "text/plain; charset=utf-8");
      }
    });
    http.Get("/api/state", [this](const httplib::Request&, httplib::Response& res) {
      std::shared_ptr<const Snapshot> s = state->Latest();
      res.set_header("Cache-Control", "no-store");
      res.set_content(s->json.empty() ? std::string("{}") : s->json, "application/json");
    });
    http.Get("/api/history", [this](const httplib::Request&, httplib::Response& res) {
      res.set_header("Cache-Control", "no-store");
      res.set_content(*state->HistoryJson(), "application/json");
    });
    http.Get("/api/stream", [this](const httplib::Request&, httplib::Response& res) {
      if (streams_active.fetch_add(1) >= options.max_streams) {
        --streams_active;
        ++streams_refused;
        res.status = 503;
        res.set_header("Retry-After", "5");
        res.set_content("503 too many stream clients\n", "text/plain; charset=utf-8");
        return;
      }
      ++streams_opened;
      res.set_header("Cache-Control", "no-store");
      res.set_header("X-Accel-Buffering", "no");
      auto last_version = std::make_shared<uint64_t>(0);
      auto counted = std::make_shared<bool>(true);
      res.set_chunked_content_provider(
          "text/event-stream",
          [this, last_version](size_t, httplib::DataSink& sink) {
            if (*last_version == 0) {
              static const char kHello[] = "retry: 1000\n\n";
              if (!sink.write(kHello, sizeof kHello - 1)) {
                ++streams_dropped;
                return false;
              }
            }
            std::shared_ptr<const Snapshot> s;
            while (!stopping && s == nullptr) {
              s = state->WaitNewer(*last_version, std::chrono::milliseconds(200));
              if (s == nullptr && !stopping && !sink.is_writable()) return false;
            }
            if (stopping) return false;
            *last_version = s->version;
            std::string event = fmt::format("id: {}\ndata: ", s->version);
            event += s->json;
            event += "\n\n";
            if (!sink.write(event.data(), event.size())) {
              ++streams_dropped;
              return false;
            }
            ++events_sent;
            return true;
          },
          [this, counted](bool) {
            if (*counted) {
              *counted = false;
              --streams_active;
            }
          });
    });
    http.Get(R"(/.*)", [](const httplib::Request& req, httplib::Response& res) {
      const WebAsset* a = FindWebAsset(req.path == "/index.html" ? "/" : req.path);
      if (a == nullptr) {
        res.status = 404;
        return;
      }
      res.set_header("Cache-Control", "no-cache");
      res.set_content(a->body, a->size, a->content_type);
    });
  }
};

DashboardServer::DashboardServer(const ServerOptions& options)
    : options_(options), impl_(std::make_unique<Impl>()) {}

DashboardServer::~DashboardServer() { Stop(); }

Result<std::unique_ptr<DashboardServer>> DashboardServer::Start(DashboardState* state,
                                                                const ServerOptions& options) {
  if (state == nullptr) return InvalidArgumentError("no dashboard state");
  if (!(options.event_rate_Hz >= 1.0 && options.event_rate_Hz <= 100.0)) {
    return OutOfRangeError("event rate must be within 1..100 Hz");
  }
  if (options.max_streams < 1) return OutOfRangeError("max_streams must be at least 1");
  std::unique_ptr<DashboardServer> s(new DashboardServer(options));
  Impl& m = *s->impl_;
  m.state = state;
  m.options = options;
  // One thread per stream client plus a few for the other requests; a
  // client beyond that waits for a free thread (or gets 503 for a stream).
  const size_t threads = static_cast<size_t>(options.max_streams) + 8;
  m.http.new_task_queue = [threads] { return new httplib::ThreadPool(threads); };
  const auto timeout = std::chrono::duration<double>(options.write_timeout_s);
  m.http.set_write_timeout(std::chrono::duration_cast<std::chrono::microseconds>(timeout));
  m.http.set_read_timeout(std::chrono::seconds(5));
  m.http.set_keep_alive_timeout(2);
  m.http.set_payload_max_length(4096);
  // A bounded kernel send buffer per client: a client that stops reading
  // fills it quickly and is dropped at the write timeout.
  // SO_REUSEADDR (a restart binds at once) but not httplib's default
  // SO_REUSEPORT, with which a second dashboard would bind the same port and
  // share its clients.
  m.http.set_socket_options([](socket_t sock) {
    int yes = 1;
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
    int bytes = 256 * 1024;
    setsockopt(sock, SOL_SOCKET, SO_SNDBUF, &bytes, sizeof bytes);
  });
  m.Routes();
  if (options.host.find(':') != std::string::npos) m.http.set_address_family(AF_INET6);
  if (options.port == 0) {
    s->port_ = m.http.bind_to_any_port(options.host);
    if (s->port_ < 0) s->port_ = 0;
  } else if (m.http.bind_to_port(options.host, options.port)) {
    s->port_ = options.port;
  }
  if (s->port_ <= 0) {
    return UnavailableError(
        fmt::format("cannot listen on {}:{} (address in use, or not an "
                    "address of this host)",
                    options.host, options.port));
  }
  state->Update(NowUtime());  // /api/state answers from the first request
  m.ticker_thread = std::thread(&Impl::Ticker, &m);
  m.listen_thread = std::thread([&m] { m.http.listen_after_bind(); });
  // httplib's stop() does nothing until the listen loop has begun, and a
  // loop that begins after it never ends: a Stop() right after Start() (a
  // campaign refused at once) would then join forever. So Start returns
  // once the loop runs (it begins within a scheduler tick; 5 s bound).
  for (int k = 0; k < 5000 && !m.http.is_running(); ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  return s;
}

void DashboardServer::Stop() {
  if (impl_ == nullptr) return;
  Impl& m = *impl_;
  {
    std::lock_guard<std::mutex> lock(m.ticker_mu);
    if (m.stopping && !m.ticker_thread.joinable() && !m.listen_thread.joinable()) return;
    m.stopping = true;
  }
  m.ticker_cv.notify_all();
  if (m.ticker_thread.joinable()) m.ticker_thread.join();
  m.http.stop();
  if (m.listen_thread.joinable()) m.listen_thread.join();
}

std::string DashboardServer::url() const {
  const bool v6 = options_.host.find(':') != std::string::npos;
  return fmt::format("http://{}{}{}:{}/", v6 ? "[" : "", options_.host, v6 ? "]" : "", port_);
}

ServerStats DashboardServer::stats() const {
  ServerStats s;
  s.requests = impl_->requests;
  s.streams_opened = impl_->streams_opened;
  s.streams_refused = impl_->streams_refused;
  s.streams_dropped = impl_->streams_dropped;
  s.events_sent = impl_->events_sent;
  s.streams_active = impl_->streams_active;
  return s;
}

}  // namespace samara::dashboard
