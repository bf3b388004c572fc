// `samara run --dashboard [HOST:PORT]`: the live page of `samara
// dashboard`, served in-process for the campaign being run. Every message
// a run records also reaches the dashboard's state through the runner's
// sinks (no LCM hop, so nothing is lost at --time-scale 0), and the
// campaign's progress (run i/N, configuration, ETA) through a console that
// forwards to the operator's.
#pragma once

#include <chrono>
#include <memory>
#include <string>

#include "drivers/runtime/campaign_runner.h"
#include "drivers/runtime/message_sink.h"
#include "lib/dashboard/dashboard_server.h"
#include "lib/dashboard/dashboard_state.h"

namespace samara::cli {

inline constexpr char kDefaultDashboardAddress[] = "127.0.0.1:8080";

class CampaignDashboard final : public runtime::MessageSink {
 public:
  // Binds `listen` and starts serving; a CommandError (kExitBadInput) names
  // the address when it cannot (busy port), before anything moves.
  static std::unique_ptr<CampaignDashboard> Start(const std::string& listen);
  ~CampaignDashboard() override;

  // On the control loop's thread: a short lock in the state, no I/O.
  void Write(const std::string& channel, int64_t utime, const uint8_t* data, size_t size) override;

  // The operator's console, with the campaign's progress also shown on the page.
  std::unique_ptr<runtime::CampaignConsole> Forwarding(runtime::CampaignConsole* operator_console);

  // Stops serving (the campaign ended) and prints one summary line on stdout.
  void Stop();
  std::string url() const { return server_->url(); }

 private:
  CampaignDashboard() = default;
  dashboard::DashboardState state_;  // outlives the server
  std::unique_ptr<dashboard::DashboardServer> server_;
  bool stopped_ = false;
};

}  // namespace samara::cli
