// LCM behind a small typed interface (after Drake's DrakeLcmInterface), so
// drivers and tools publish and subscribe without touching LCM's C API, and
// tests run in-process on memq:// or over udpm://…?ttl=0.
//
// Handlers run on the thread that calls HandleFor(). A handler never throws
// through LCM's C callback: an exception is caught, counted and reported by
// handler_errors().
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "lib/common/status.h"

namespace samara::bus {

// LCM_DEFAULT_URL if set, else host-only multicast (ttl=0), per docs/cli.md.
std::string DefaultLcmUrl();

class LcmBus {
 public:
  // Opens the bus; check ok() (LCM cannot open e.g. without a multicast route).
  explicit LcmBus(const std::string& url);
  ~LcmBus();
  LcmBus(const LcmBus&) = delete;
  LcmBus& operator=(const LcmBus&) = delete;

  Status status() const { return status_; }
  bool ok() const { return status_.ok(); }
  const std::string& url() const { return url_; }
  lcm::LCM& raw() { return *lcm_; }

  template <typename Msg>
  Status Publish(const std::string& channel, const Msg& msg) {
    if (!ok()) return status_;
    if (lcm_->publish(channel, &msg) != 0) {
      return UnavailableError("LCM publish on " + channel + " failed");
    }
    return Status::Ok();
  }

  // Subscribes to a channel (a POSIX regex, as LCM takes) with a typed
  // handler; `queue_capacity` sets LCM's per-subscription queue (default 30
  // in LCM, which silently drops the newest when full).
  template <typename Msg>
  Status Subscribe(const std::string& channel_regex,
                   std::function<void(const std::string& channel, const Msg&)> handler,
                   int queue_capacity = 1000) {
    if (!ok()) return status_;
    auto* holder = new TypedHandler<Msg>{std::move(handler), this};
    handlers_.emplace_back(holder);
    lcm::Subscription* sub =
        lcm_->subscribeFunction(channel_regex, &TypedHandler<Msg>::Handle, holder);
    if (sub == nullptr) return InvalidArgumentError("cannot subscribe to '" + channel_regex + "'");
    sub->setQueueCapacity(queue_capacity);
    return Status::Ok();
  }

  // Dispatches pending messages for up to timeout_ms. Returns the number of
  // handle calls made (0 on timeout), or an error if LCM failed.
  Result<int> HandleFor(int timeout_ms);

  uint64_t handler_errors() const { return handler_errors_; }

 private:
  struct HandlerBase {
    virtual ~HandlerBase() = default;
  };
  template <typename Msg>
  struct TypedHandler : HandlerBase {
    std::function<void(const std::string&, const Msg&)> fn;
    LcmBus* bus;
    TypedHandler(std::function<void(const std::string&, const Msg&)> f, LcmBus* b)
        : fn(std::move(f)), bus(b) {}
    static void Handle(const lcm::ReceiveBuffer*, const std::string& channel, const Msg* msg,
                       TypedHandler* self) {
      try {
        self->fn(channel, *msg);
      } catch (...) {
        ++self->bus->handler_errors_;
      }
    }
  };

  std::string url_;
  std::unique_ptr<lcm::LCM> lcm_;
  Status status_;
  std::vector<std::unique_ptr<HandlerBase>> handlers_;
  uint64_t handler_errors_ = 0;
};

}  // namespace samara::bus
