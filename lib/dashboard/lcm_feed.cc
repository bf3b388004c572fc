#include "lib/dashboard/lcm_feed.h"

#include <lcm/lcm.h>

#include "lib/logio/logger.h"

namespace samara::dashboard {

Result<std::unique_ptr<LcmFeed>> LcmFeed::Start(DashboardState* state,
                                                const LcmFeedOptions& options) {
  if (state == nullptr) return InvalidArgumentError("no dashboard state");
  std::unique_ptr<LcmFeed> f(new LcmFeed());
  f->state_ = state;
  // Bursts of a 7 kHz load cell must not overflow the socket while the
  // receive thread is descheduled.
  f->url_ = logio::WithReceiveBuffer(options.url.empty() ? bus::DefaultLcmUrl() : options.url);
  f->bus_ = std::make_unique<bus::LcmBus>(f->url_);
  if (!f->bus_->ok()) return f->bus_->status();
  lcm_t* lcm = f->bus_->raw().getUnderlyingLCM();
  lcm_subscription_t* sub = lcm_subscribe(
      lcm, options.channel_regex.c_str(),
      [](const lcm_recv_buf_t* rbuf, const char* channel, void* self) {
        // The receive thread's only work: one state update per message.
        static_cast<LcmFeed*>(self)->state_->OnEncoded(channel, rbuf->data, rbuf->data_size,
                                                       rbuf->recv_utime);
      },
      f.get());
  if (sub == nullptr) {
    return InvalidArgumentError("cannot subscribe to channel regex '" + options.channel_regex +
                                "'");
  }
  lcm_subscription_set_queue_capacity(sub, options.queue_capacity);
  f->subscription_ = sub;
  f->running_ = true;
  f->thread_ = std::thread(&LcmFeed::ReceiveLoop, f.get());
  return f;
}

LcmFeed::~LcmFeed() { Stop(); }

void LcmFeed::ReceiveLoop() {
  lcm_t* lcm = bus_->raw().getUnderlyingLCM();
  while (running_.load(std::memory_order_relaxed)) {
    if (lcm_handle_timeout(lcm, 50) < 0) {
      std::lock_guard<std::mutex> lock(error_mu_);
      error_ = UnavailableError("LCM receive failed on " + url_);
      return;
    }
  }
}

void LcmFeed::Stop() {
  running_ = false;
  if (thread_.joinable()) thread_.join();
  if (subscription_ != nullptr) {
    lcm_unsubscribe(bus_->raw().getUnderlyingLCM(),
                    static_cast<lcm_subscription_t*>(subscription_));
    subscription_ = nullptr;
  }
}

Status LcmFeed::health() const {
  std::lock_guard<std::mutex> lock(error_mu_);
  return error_;
}

}  // namespace samara::dashboard
