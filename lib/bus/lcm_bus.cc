#include "lib/bus/lcm_bus.h"

#include <cstdlib>

namespace samara::bus {

std::string DefaultLcmUrl() {
  if (const char* env = std::getenv("LCM_DEFAULT_URL"); env != nullptr && *env != '\0') return env;
  return "udpm://239.255.76.67:7667?ttl=0";
}

LcmBus::LcmBus(const std::string& url) : url_(url), lcm_(std::make_unique<lcm::LCM>(url)) {
  if (!lcm_->good()) status_ = UnavailableError("cannot open LCM at '" + url + "'");
}

LcmBus::~LcmBus() = default;

Result<int> LcmBus::HandleFor(int timeout_ms) {
  if (!ok()) return status_;
  int n = lcm_->handleTimeout(timeout_ms);
  if (n < 0) return UnavailableError("LCM handle failed on " + url_);
  return n;
}

}  // namespace samara::bus
