#include "apps/samara/run_dashboard.h"

#include <cstdio>

#include "apps/samara/commands.h"
#include "apps/samara/exit_codes.h"
#include "drivers/interfaces/samples.h"

namespace samara::cli {
namespace {

// Forwards everything to the operator's console; the progress also goes to
// the dashboard's state, at most every 0.1 s of wall time (OnTick runs every
// control tick).
class ForwardingConsole final : public runtime::CampaignConsole {
 public:
  ForwardingConsole(runtime::CampaignConsole* inner, dashboard::DashboardState* state)
      : inner_(inner), state_(state) {}
  bool Prompt(const campaign::PlannedRun& run, const std::string& text, int i, int n,
              const std::atomic<bool>* stop) override {
    return inner_->Prompt(run, text, i, n, stop);
  }
  void OnRunStart(const runtime::CampaignProgress& p) override {
    inner_->OnRunStart(p);
    Publish(p);
  }
  void OnMarker(const runtime::CampaignProgress& p, const samara::run_marker_t& marker) override {
    inner_->OnMarker(p, marker);
    Publish(p);
  }
  void OnTick(const runtime::CampaignProgress& p) override {
    inner_->OnTick(p);
    if (std::chrono::steady_clock::now() >= next_) Publish(p);
  }
  void OnRunEnd(const runtime::RunRecord& record) override { inner_->OnRunEnd(record); }

 private:
  void Publish(const runtime::CampaignProgress& p) {
    dashboard::CampaignStatus s;
    s.run = p.run;
    s.runs = p.runs;
    if (p.planned != nullptr) s.config = p.planned->config;
    s.elapsed_wall_s = p.elapsed_wall_s;
    s.eta_wall_s = p.eta_wall_s;
    state_->SetCampaignStatus(s);
    next_ = std::chrono::steady_clock::now() + std::chrono::milliseconds(100);
  }
  runtime::CampaignConsole* inner_;
  dashboard::DashboardState* state_;
  std::chrono::steady_clock::time_point next_{};
};

}  // namespace

std::unique_ptr<CampaignDashboard> CampaignDashboard::Start(const std::string& listen) {
  auto address = dashboard::ParseListenAddress(listen);
  if (!address.ok()) throw CommandError{"--dashboard: " + address.status().message(), kExitUsage};
  std::unique_ptr<CampaignDashboard> d(new CampaignDashboard());
  dashboard::ServerOptions so;
  so.host = address->first;
  so.port = address->second;
  auto server = dashboard::DashboardServer::Start(&d->state_, so);
  if (!server.ok()) {
    throw CommandError{"--dashboard: " + server.status().message() + "; nothing was moved",
                       kExitBadInput};
  }
  d->server_ = std::move(*server);
  if (!dashboard::IsLoopbackHost(so.host)) {
    std::fprintf(stderr,
                 "samara run: warning: dashboard on %s: any host that reaches this address can "
                 "read the rig's data (the page is read-only)\n",
                 so.host.c_str());
  }
  std::fprintf(stderr, "samara run: dashboard serving %s\n", d->url().c_str());
  return d;
}

CampaignDashboard::~CampaignDashboard() {
  if (server_) server_->Stop();
}

void CampaignDashboard::Write(const std::string& channel, int64_t /*utime*/, const uint8_t* data,
                              size_t size) {
  // Received now, on the host clock (the state judges rates and silence on
  // it); the message's own utime, on the rig clock, is inside the bytes.
  state_.OnEncoded(channel, data, size, drivers::HostUtimeNow());
}

std::unique_ptr<runtime::CampaignConsole> CampaignDashboard::Forwarding(
    runtime::CampaignConsole* operator_console) {
  return std::make_unique<ForwardingConsole>(operator_console, &state_);
}

void CampaignDashboard::Stop() {
  if (stopped_) return;
  stopped_ = true;
  server_->Stop();
  const dashboard::FeedCounters c = state_.counters();
  const dashboard::ServerStats s = server_->stats();
  std::printf(
      "dashboard %s: %llu messages (%llu lost by sequence, %llu undecodable), %llu requests, "
      "%llu streams, %llu events sent\n",
      url().c_str(), static_cast<unsigned long long>(c.messages),
      static_cast<unsigned long long>(c.sequence_lost),
      static_cast<unsigned long long>(c.decode_errors), static_cast<unsigned long long>(s.requests),
      static_cast<unsigned long long>(s.streams_opened),
      static_cast<unsigned long long>(s.events_sent));
}

}  // namespace samara::cli
