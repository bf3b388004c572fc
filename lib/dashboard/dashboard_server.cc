#include "lib/dashboard/dashboard_server.h"

#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <functional>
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

using SteadyClock = std::chrono::steady_clock;

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// What the worker that runs a connection knows of it beyond its socket:
// when it was accepted, and whether it is to be refused at once.
struct ConnectionTicket {
  SteadyClock::time_point accepted{};
  bool refuse = false;
};
thread_local ConnectionTicket t_ticket;

// httplib's ThreadPool queues every accepted connection without bound (each
// an open descriptor): this one holds at most max_pending, and runs the
// connection beyond that on the accept thread itself, marked to be refused,
// so it is answered 503 and closed at once.
class BoundedWorkers : public httplib::TaskQueue {
 public:
  BoundedWorkers(size_t workers, size_t max_pending) : max_pending_(max_pending) {
    for (size_t k = 0; k < workers; ++k) threads_.emplace_back([this] { Work(); });
  }
  void enqueue(std::function<void()> fn) override {
    const auto accepted = SteadyClock::now();
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (!shutdown_ && jobs_.size() < max_pending_) {
        jobs_.push_back({std::move(fn), accepted});
        cv_.notify_one();
        return;
      }
    }
    t_ticket = {accepted, true};
    fn();
    t_ticket = {};
  }
  void shutdown() override {
    {
      std::lock_guard<std::mutex> lock(mu_);
      shutdown_ = true;
    }
    cv_.notify_all();
    for (std::thread& t : threads_) t.join();
  }

 private:
  struct Job {
    std::function<void()> fn;
    SteadyClock::time_point accepted;
  };
  void Work() {
    for (;;) {
      Job job;
      {
        std::unique_lock<std::mutex> lock(mu_);
        cv_.wait(lock, [&] { return shutdown_ || !jobs_.empty(); });
        if (jobs_.empty()) return;  // shut down, and every queued connection closed
        job = std::move(jobs_.front());
        jobs_.pop_front();
      }
      t_ticket = {job.accepted, false};
      job.fn();
      t_ticket = {};
    }
  }
  const size_t max_pending_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<Job> jobs_;
  bool shutdown_ = false;
  std::vector<std::thread> threads_;
};

// A connection's stream: every read is due by one deadline (accept +
// request_timeout), not per read as in httplib's own, so a client that
// sends a byte now and then cannot keep its worker; each write is due
// within the write timeout.
class DeadlineStream : public httplib::Stream {
 public:
  DeadlineStream(socket_t sock, SteadyClock::time_point read_deadline,
                 std::chrono::milliseconds write_timeout, const std::atomic<bool>& stopping)
      : sock_(sock),
        read_deadline_(read_deadline),
        write_timeout_(write_timeout),
        stopping_(stopping) {}

  bool is_readable() const override { return Wait(POLLIN, RemainingReadMs()) > 0; }
  bool is_writable() const override {
    if (Wait(POLLOUT, static_cast<int>(write_timeout_.count())) <= 0) return false;
    char c;
    const ssize_t n = recv(sock_, &c, 1, MSG_PEEK | MSG_DONTWAIT);
    return !(n == 0 || (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK));  // peer gone
  }
  ssize_t read(char* ptr, size_t size) override {
    if (pos_ < len_) return Take(ptr, size);
    // In slices, so that Stop() does not wait for a slow client's deadline.
    for (;;) {
      const int ms = RemainingReadMs();
      if (ms <= 0) {
        timed_out_ = true;
        return -1;
      }
      if (stopping_) return -1;
      const int r = Wait(POLLIN, std::min(ms, 100));
      if (r < 0) return -1;
      if (r > 0) break;
    }
    ssize_t n;
    do {
      n = recv(sock_, buffer_, sizeof buffer_, 0);
    } while (n < 0 && errno == EINTR);
    if (n <= 0) return n;
    pos_ = 0;
    len_ = static_cast<size_t>(n);
    return Take(ptr, size);
  }
  ssize_t write(const char* ptr, size_t size) override {
    if (!is_writable()) return -1;
    ssize_t n;
    do {
      n = send(sock_, ptr, size, MSG_NOSIGNAL);
    } while (n < 0 && errno == EINTR);
    return n;
  }
  void get_remote_ip_and_port(std::string& ip, int& port) const override {
    sockaddr_storage a{};
    socklen_t n = sizeof a;
    if (getpeername(sock_, reinterpret_cast<sockaddr*>(&a), &n) == 0) Numeric(a, n, ip, port);
  }
  void get_local_ip_and_port(std::string& ip, int& port) const override {
    sockaddr_storage a{};
    socklen_t n = sizeof a;
    if (getsockname(sock_, reinterpret_cast<sockaddr*>(&a), &n) == 0) Numeric(a, n, ip, port);
  }
  socket_t socket() const override { return sock_; }
  bool timed_out() const { return timed_out_; }

 private:
  static void Numeric(const sockaddr_storage& a, socklen_t n, std::string& ip, int& port) {
    char host[NI_MAXHOST], serv[NI_MAXSERV];
    if (getnameinfo(reinterpret_cast<const sockaddr*>(&a), n, host, sizeof host, serv, sizeof serv,
                    NI_NUMERICHOST | NI_NUMERICSERV) == 0) {
      ip = host;
      port = std::atoi(serv);
    }
  }
  int RemainingReadMs() const {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(read_deadline_ - SteadyClock::now());
    return static_cast<int>(std::max<int64_t>(0, left.count()));
  }
  int Wait(short events, int ms) const {
    pollfd p{sock_, events, 0};
    int r;
    do {
      r = poll(&p, 1, ms);
    } while (r < 0 && errno == EINTR);
    return r > 0 && (p.revents & (events | POLLHUP | POLLERR)) ? r : (r < 0 ? -1 : 0);
  }
  ssize_t Take(char* ptr, size_t size) {
    const size_t n = std::min(size, len_ - pos_);
    std::memcpy(ptr, buffer_ + pos_, n);
    pos_ += n;
    return static_cast<ssize_t>(n);
  }
  socket_t sock_;
  SteadyClock::time_point read_deadline_;
  std::chrono::milliseconds write_timeout_;
  const std::atomic<bool>& stopping_;
  char buffer_[4096];
  size_t pos_ = 0, len_ = 0;
  bool timed_out_ = false;
};

}  // namespace

std::vector<std::string> AllowedHostHeaders(const std::string& host, int port,
                                            const std::vector<std::string>& extra) {
  std::vector<std::string> names = {host, "localhost", "127.0.0.1", "::1"};
  names.insert(names.end(), extra.begin(), extra.end());
  std::vector<std::string> out;
  for (std::string n : names) {
    n = Lower(n);
    if (n.empty()) continue;
    if (n.find(':') != std::string::npos && n.front() != '[') n = "[" + n + "]";
    out.push_back(fmt::format("{}:{}", n, port));
    if (port == 80) out.push_back(n);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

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

// httplib's server with its connection handling replaced: the ticket from
// BoundedWorkers (refuse, or serve with a read deadline from the accept),
// one request per connection.
class LimitedHttpServer : public httplib::Server {
 public:
  LimitedHttpServer(const ServerOptions& options, const std::atomic<bool>& stopping)
      : options_(options), stopping_(stopping) {}
  // A larger or smaller accept queue than httplib's built-in 5: listen()
  // again on the bound socket sets the backlog anew.
  bool SetListenBacklog(int backlog) { return ::listen(svr_sock_, backlog) == 0; }
  std::atomic<uint64_t> connections_refused{0}, requests_timed_out{0};

 private:
  bool process_and_close_socket(socket_t sock) override {
    bool ok = false;
    if (t_ticket.refuse || stopping_) {
      static constexpr char k503[] =
          "HTTP/1.1 503 Service Unavailable\r\nContent-Type: text/plain; charset=utf-8\r\n"
          "Content-Length: 25\r\nRetry-After: 5\r\nConnection: close\r\n\r\n"
          "503 too many connections\n";
      (void)!send(sock, k503, sizeof k503 - 1, MSG_DONTWAIT | MSG_NOSIGNAL);
      ++connections_refused;
    } else {
      const auto deadline =
          t_ticket.accepted + std::chrono::duration_cast<SteadyClock::duration>(
                                  std::chrono::duration<double>(options_.request_timeout_s));
      DeadlineStream stream(sock, deadline,
                            std::chrono::milliseconds(
                                static_cast<int64_t>(std::ceil(options_.write_timeout_s * 1000.0))),
                            stopping_);
      bool closed = false;
      ok = process_request(stream, /*close_connection=*/true, closed, {});
      if (stream.timed_out()) ++requests_timed_out;
    }
    shutdown(sock, SHUT_RDWR);
    close(sock);
    return ok;
  }
  ServerOptions options_;
  const std::atomic<bool>& stopping_;
};

struct DashboardServer::Impl {
  explicit Impl(const ServerOptions& o) : options(o), http(options, stopping) {}
  DashboardState* state = nullptr;
  ServerOptions options;
  std::atomic<bool> stopping{false};
  LimitedHttpServer http;
  std::vector<std::string> allowed_hosts;
  std::string listen_name;  // "HOST:PORT" as a Host header spells it
  std::thread listen_thread, ticker_thread;
  std::mutex ticker_mu;
  std::condition_variable ticker_cv;

  std::atomic<uint64_t> requests{0}, streams_opened{0}, streams_refused{0}, streams_dropped{0},
      events_sent{0}, hosts_refused{0};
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
      const std::string host = Lower(req.get_header_value("Host"));
      if (std::find(allowed_hosts.begin(), allowed_hosts.end(), host) == allowed_hosts.end()) {
        ++hosts_refused;
        res.status = 421;
        res.set_content(fmt::format("421 misdirected request: this dashboard answers to Host {} "
                                    "(or localhost, 127.0.0.1, [::1] with its port)\n",
                                    listen_name),
                        "text/plain; charset=utf-8");
        return httplib::Server::HandlerResponse::Handled;
      }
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
    : options_(options), impl_(std::make_unique<Impl>(options)) {}

DashboardServer::~DashboardServer() { Stop(); }

Result<std::unique_ptr<DashboardServer>> DashboardServer::Start(DashboardState* state,
                                                                const ServerOptions& options) {
  if (state == nullptr) return InvalidArgumentError("no dashboard state");
  if (!(options.event_rate_Hz >= 1.0 && options.event_rate_Hz <= 100.0)) {
    return OutOfRangeError("event rate must be within 1..100 Hz");
  }
  if (options.max_streams < 1) return OutOfRangeError("max_streams must be at least 1");
  // Streams hold their worker: some must be left for the other requests.
  if (options.max_connections < options.max_streams + 4) {
    return OutOfRangeError("max_connections must be at least max_streams + 4");
  }
  if (options.max_pending < 0 || options.listen_backlog < 1) {
    return OutOfRangeError("max_pending must be at least 0 and listen_backlog at least 1");
  }
  if (!(options.request_timeout_s > 0.0) || !(options.write_timeout_s > 0.0)) {
    return OutOfRangeError("the request and write timeouts must be positive");
  }
  std::unique_ptr<DashboardServer> s(new DashboardServer(options));
  Impl& m = *s->impl_;
  m.state = state;
  const size_t workers = static_cast<size_t>(options.max_connections);
  const size_t pending = static_cast<size_t>(options.max_pending);
  m.http.new_task_queue = [workers, pending] { return new BoundedWorkers(workers, pending); };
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
  if (s->port_ > 0 && !m.http.SetListenBacklog(options.listen_backlog)) {
    return UnavailableError(fmt::format("cannot set the listen backlog on {}:{}: {}", options.host,
                                        s->port_, std::strerror(errno)));
  }
  if (s->port_ <= 0) {
    return UnavailableError(
        fmt::format("cannot listen on {}:{} (address in use, or not an "
                    "address of this host)",
                    options.host, options.port));
  }
  m.allowed_hosts = AllowedHostHeaders(options.host, s->port_, options.allowed_hosts);
  const bool v6 = options.host.find(':') != std::string::npos;
  m.listen_name = fmt::format("{}{}{}:{}", v6 ? "[" : "", options.host, v6 ? "]" : "", s->port_);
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
  s.connections_refused = impl_->http.connections_refused;
  s.requests_timed_out = impl_->http.requests_timed_out;
  s.hosts_refused = impl_->hosts_refused;
  return s;
}

}  // namespace samara::dashboard
