// samara dashboard [--url URL] [--listen HOST:PORT]: a live, read-only page
// of whatever rig publishes on the LCM URL (docs/cli.md "Live dashboard").
#include <signal.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>

#include "apps/samara/commands.h"
#include "apps/samara/exit_codes.h"
#include "lib/dashboard/dashboard_server.h"
#include "lib/dashboard/dashboard_state.h"
#include "lib/dashboard/lcm_feed.h"

namespace samara::cli {
namespace {

std::atomic<int> g_dashboard_signal{0};
extern "C" void OnDashboardSignal(int sig) { g_dashboard_signal = sig; }

struct DashboardCliOptions {
  std::string url;
  std::string listen = "127.0.0.1:8080";
  double status_s = 10.0;
  std::vector<std::string> allow_hosts;
};

void RunDashboard(const DashboardCliOptions& o) {
  auto address = dashboard::ParseListenAddress(o.listen);  // checked at parse time
  if (!address.ok()) throw CommandError{"--listen: " + address.status().message(), kExitUsage};
  const auto& [host, port] = *address;

  struct sigaction sa {};
  sa.sa_handler = OnDashboardSignal;
  sigemptyset(&sa.sa_mask);
  for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGQUIT}) sigaction(sig, &sa, nullptr);
  signal(SIGPIPE, SIG_IGN);  // a browser that goes away is a failed write, not a death

  dashboard::DashboardState state;
  auto feed = dashboard::LcmFeed::Start(&state, {o.url});
  if (!feed.ok()) throw CommandError{feed.status().message(), kExitBadInput};
  dashboard::ServerOptions so;
  so.host = host;
  so.port = port;
  so.allowed_hosts = o.allow_hosts;
  auto server = dashboard::DashboardServer::Start(&state, so);
  if (!server.ok()) throw CommandError{server.status().message(), kExitBadInput};

  if (!dashboard::IsLoopbackHost(host)) {
    std::fprintf(stderr,
                 "samara dashboard: warning: listening on %s: any host that reaches this address "
                 "can read the rig's data (the page is read-only)\n",
                 host.c_str());
  }
  std::fprintf(stderr, "samara dashboard: serving %s from LCM %s (Ctrl-C to stop)\n",
               (*server)->url().c_str(), (*feed)->url().c_str());

  auto next_status = std::chrono::steady_clock::now() + std::chrono::duration<double>(o.status_s);
  uint64_t messages_at_status = 0;
  while (g_dashboard_signal == 0 && (*feed)->health().ok()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (o.status_s > 0 && std::chrono::steady_clock::now() >= next_status) {
      const dashboard::FeedCounters c = state.counters();
      const dashboard::ServerStats s = (*server)->stats();
      std::fprintf(stderr, "samara dashboard: %.0f msg/s, %llu lost, %d stream clients\n",
                   (c.messages - messages_at_status) / o.status_s,
                   static_cast<unsigned long long>(c.sequence_lost + c.feed_overflows),
                   s.streams_active);
      messages_at_status = c.messages;
      next_status += std::chrono::duration<double>(o.status_s);
    }
  }
  (*server)->Stop();
  (*feed)->Stop();
  const dashboard::FeedCounters c = state.counters();
  const dashboard::ServerStats s = (*server)->stats();
  std::printf(
      "samara dashboard: %llu messages (%llu lost by sequence, %llu undecodable), "
      "%llu requests, %llu streams, %llu events sent\n",
      static_cast<unsigned long long>(c.messages), static_cast<unsigned long long>(c.sequence_lost),
      static_cast<unsigned long long>(c.decode_errors), static_cast<unsigned long long>(s.requests),
      static_cast<unsigned long long>(s.streams_opened),
      static_cast<unsigned long long>(s.events_sent));
  if (Status h = (*feed)->health(); !h.ok()) throw CommandError{h.message(), kExitBadInput};
}

}  // namespace

void AddDashboardCommand(CLI::App& app) {
  auto opt = std::make_shared<DashboardCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "dashboard",
      "Serve a live, read-only page of the rig publishing on LCM (plots, progress, "
      "channel health, live C_T/C_Q) until SIGINT/SIGTERM");
  cmd->add_option("--url", opt->url,
                  "LCM URL (default LCM_DEFAULT_URL, else udpm://239.255.76.67:7667?ttl=0)");
  cmd->add_option("--listen", opt->listen,
                  "HOST:PORT to serve on; a non-loopback address exposes the page to that network")
      ->capture_default_str()
      ->check(CLI::Validator(
          [](std::string& v) {
            auto a = dashboard::ParseListenAddress(v);
            return a.ok() ? std::string() : a.status().message();
          },
          "HOST:PORT"));
  cmd->add_option("--allow-host", opt->allow_hosts,
                  "a Host name the page answers to besides the listen address and localhost "
                  "(e.g. the rig PC's name when listening on 0.0.0.0); repeatable")
      ->type_name("NAME");
  cmd->add_option("--status-s", opt->status_s, "status line period on stderr [s], 0 = none")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->callback([opt] { RunDashboard(*opt); });
}

}  // namespace samara::cli
