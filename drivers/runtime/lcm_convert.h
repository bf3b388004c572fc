// Sample structs → samara::*_t messages, and an encoder that publishes
// through one reusable buffer so the steady-state publish path does not
// allocate (lcm::LCM::publish(msg) allocates a buffer per message).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "drivers/interfaces/devices.h"
#include "samara/device_status_t.hpp"
#include "samara/force_torque_t.hpp"
#include "samara/power_t.hpp"
#include "samara/supply_state_t.hpp"
#include "samara/tachometer_t.hpp"
#include "samara/turntable_state_t.hpp"
#include "lib/common/status.h"

namespace samara::runtime {

void ToLcm(const drivers::ForceTorqueSample& s, samara::force_torque_t* m);
void ToLcm(const drivers::PowerSample& s, samara::power_t* m);
void ToLcm(const drivers::TachometerSample& s, samara::tachometer_t* m);
void ToLcm(const drivers::TurntableState& s, samara::turntable_state_t* m);
void ToLcm(const drivers::SupplyChannelState& s, samara::supply_state_t* m);

class MessageEncoder {
 public:
  // Encodes msg into the internal buffer (grown only when a message is
  // larger than any before) and returns the bytes.
  template <typename Msg>
  Result<std::pair<const uint8_t*, int>> Encode(const Msg& msg) {
    const int n = msg.getEncodedSize();
    if (n < 0) return InvalidArgumentError("message cannot be encoded");
    if (buffer_.size() < static_cast<size_t>(n)) buffer_.resize(static_cast<size_t>(n));
    if (msg.encode(buffer_.data(), 0, n) != n) return InternalError("LCM encode failed");
    return std::pair<const uint8_t*, int>(buffer_.data(), n);
  }
  template <typename Msg>
  Status Publish(lcm::LCM& lcm, const std::string& channel, const Msg& msg) {
    auto bytes = Encode(msg);
    if (!bytes.ok()) return bytes.status();
    if (lcm.publish(channel, bytes->first, static_cast<unsigned int>(bytes->second)) != 0) {
      return UnavailableError("LCM publish on " + channel + " failed");
    }
    return Status::Ok();
  }

 private:
  std::vector<uint8_t> buffer_ = std::vector<uint8_t>(512);
};

}  // namespace samara::runtime
