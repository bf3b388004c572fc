// The LCM side of `samara dashboard`: one subscription to every channel of
// a URL, whose receive thread hands each message to a DashboardState and
// does nothing else. It never publishes: nothing the dashboard does can
// reach the rig.
#pragma once

#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "lib/bus/lcm_bus.h"
#include "lib/common/status.h"
#include "lib/dashboard/dashboard_state.h"

namespace samara::dashboard {

struct LcmFeedOptions {
  std::string url;  // "" = bus::DefaultLcmUrl()
  std::string channel_regex = ".*";
  int queue_capacity = 1 << 16;  // LCM's per-subscription queue (default 30)
};

class LcmFeed {
 public:
  // Subscribes and starts the receive thread. The state outlives the feed.
  static Result<std::unique_ptr<LcmFeed>> Start(DashboardState* state,
                                                const LcmFeedOptions& options);
  ~LcmFeed();
  LcmFeed(const LcmFeed&) = delete;
  LcmFeed& operator=(const LcmFeed&) = delete;

  // Stops receipt (joins the thread); idempotent.
  void Stop();
  // The URL listened on (with the 8 MiB receive buffer a udpm:// URL gets).
  const std::string& url() const { return url_; }
  // Not OK once LCM's receive failed.
  Status health() const;

 private:
  LcmFeed() = default;
  void ReceiveLoop();

  DashboardState* state_ = nullptr;
  std::string url_;
  std::unique_ptr<bus::LcmBus> bus_;
  void* subscription_ = nullptr;
  std::atomic<bool> running_{false};
  std::thread thread_;
  mutable std::mutex error_mu_;
  Status error_;
};

}  // namespace samara::dashboard
