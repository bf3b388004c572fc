// The feeding side of `samara dashboard` (lib/dashboard/dashboard_state.h)
// on hostile bus traffic: arbitrary bytes on any channel, and well-formed
// messages of every samara type carrying hostile values (NaN, ±inf, 1e308,
// denormals, wild times and sequence numbers), interleaved with snapshots
// at arbitrary wall times. Invariants:
//  - no crash, whatever arrives (the state runs in the LCM receive thread);
//  - every snapshot and the history are strict JSON (no NaN or Infinity
//    leaks into what the page reads) and the snapshot is an object;
//  - OnMessage(m) has exactly the effect of OnEncoded(encode(m)) on m's
//    channel: two states fed the two ways publish the same snapshots;
//  - the counters add up: every message fed is counted, decode errors
//    never exceed them.
#include <fuzzer/FuzzedDataProvider.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "lcmtypes/channels.h"
#include "lib/dashboard/dashboard_state.h"
#include "test/fuzz/fuzz_check.h"

namespace {

using samara::dashboard::DashboardOptions;
using samara::dashboard::DashboardState;

double Value(FuzzedDataProvider& in) {
  switch (in.ConsumeIntegralInRange<int>(0, 9)) {
    case 0:
      return std::numeric_limits<double>::quiet_NaN();
    case 1:
      return in.ConsumeBool() ? HUGE_VAL : -HUGE_VAL;
    case 2:
      return in.ConsumeBool() ? 1e308 : -1e308;
    case 3:
      return in.ConsumeBool() ? 5e-324 : -0.0;
    case 4:
      return in.ConsumeFloatingPoint<double>();
    default:
      return in.ConsumeFloatingPointInRange<double>(-100.0, 100.0);
  }
}

int64_t Time(FuzzedDataProvider& in, int64_t now) {
  switch (in.ConsumeIntegralInRange<int>(0, 7)) {
    case 0:
      return in.ConsumeIntegral<int64_t>();
    case 1:
      return 0;
    case 2:
      return now - in.ConsumeIntegralInRange<int64_t>(0, 10'000'000);
    default:
      return now + in.ConsumeIntegralInRange<int64_t>(-1000, 100'000);
  }
}

// An LCM string is a C string: it cannot carry a NUL (lcm-gen's encode
// stops at one), so the text of a message has none. Any other byte goes.
std::string Text(FuzzedDataProvider& in, size_t max = 64) {
  std::string s = in.ConsumeRandomLengthString(max);
  std::erase(s, '\0');
  return s;
}

const char* const kChannels[] = {
    samara::channels::kForceTorque,      samara::channels::kTurntableState,
    samara::channels::kTurntableCommand, samara::channels::kPower,
    samara::channels::kSupplyState,      samara::channels::kSupplyCommand,
    samara::channels::kTachometer,       samara::channels::kRunMarker,
    samara::channels::kLogInfo,          samara::channels::kDeviceStatus,
    samara::channels::kSession};

// lcm-gen's fingerprint of the type a channel carries (0 for others).
uint64_t FingerprintOf(const std::string& channel) {
  using namespace samara::channels;
  if (channel == kForceTorque) return static_cast<uint64_t>(samara::force_torque_t::getHash());
  if (channel == kTurntableState)
    return static_cast<uint64_t>(samara::turntable_state_t::getHash());
  if (channel == kTurntableCommand)
    return static_cast<uint64_t>(samara::turntable_command_t::getHash());
  if (channel == kPower) return static_cast<uint64_t>(samara::power_t::getHash());
  if (channel == kSupplyState) return static_cast<uint64_t>(samara::supply_state_t::getHash());
  if (channel == kSupplyCommand) return static_cast<uint64_t>(samara::supply_command_t::getHash());
  if (channel == kTachometer) return static_cast<uint64_t>(samara::tachometer_t::getHash());
  if (channel == kRunMarker) return static_cast<uint64_t>(samara::run_marker_t::getHash());
  if (channel == kLogInfo) return static_cast<uint64_t>(samara::log_info_t::getHash());
  if (channel == kDeviceStatus) return static_cast<uint64_t>(samara::device_status_t::getHash());
  if (channel == kSession) return static_cast<uint64_t>(samara::session_info_t::getHash());
  return 0;
}

// The two states, fed the two ways.
struct Pair {
  DashboardState by_message, by_bytes;
  uint64_t fed = 0;

  explicit Pair(const DashboardOptions& o) : by_message(o), by_bytes(o) {}

  void Bytes(const std::string& channel, const std::string& bytes, int64_t rx) {
    by_message.OnEncoded(channel, bytes.data(), bytes.size(), rx);
    by_bytes.OnEncoded(channel, bytes.data(), bytes.size(), rx);
    ++fed;
  }
  // A message on its own channel (`own`), as in-process publishers send
  // them: one state takes it decoded, the other encoded. On any other
  // channel both take the bytes (the channel decides the type).
  template <typename Msg>
  void Message(const std::string& channel, const char* own, const Msg& m, int64_t rx) {
    std::vector<uint8_t> buf(static_cast<size_t>(m.getEncodedSize()));
    FUZZ_CHECK(m.encode(buf.data(), 0, static_cast<int>(buf.size())) ==
               static_cast<int>(buf.size()));
    if (channel == own) {
      by_message.OnMessage(channel, m, rx);
      by_bytes.OnEncoded(channel, buf.data(), buf.size(), rx);
      ++fed;
    } else {
      Bytes(channel, std::string(buf.begin(), buf.end()), rx);
    }
  }
};

void CheckJson(const std::string& text) {
  const auto parsed = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  FUZZ_CHECK(!parsed.is_discarded());
}

void Snapshot(Pair& p, int64_t wall) {
  auto a = p.by_message.Update(wall);
  auto b = p.by_bytes.Update(wall);
  FUZZ_CHECK(a != nullptr && b != nullptr);
  const auto parsed = nlohmann::json::parse(a->json, nullptr, false);
  FUZZ_CHECK(!parsed.is_discarded() && parsed.is_object());
  if (a->json != b->json) {
    size_t at = 0;
    while (at < a->json.size() && at < b->json.size() && a->json[at] == b->json[at]) ++at;
    const size_t from = at < 200 ? 0 : at - 200;
    std::fprintf(stderr, "OnMessage snapshot ...%s\nOnEncoded snapshot ...%s\n",
                 a->json.substr(from, 400).c_str(), b->json.substr(from, 400).c_str());
  }
  FUZZ_CHECK(a->json == b->json);
  CheckJson(*p.by_message.HistoryJson());
  FUZZ_CHECK(*p.by_message.HistoryJson() == *p.by_bytes.HistoryJson());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  FuzzedDataProvider in(data, size);
  // Small tables, so the caps are reached within one input.
  DashboardOptions o;
  o.window_s = 5.0;
  o.bin_s = 0.05;
  o.max_window_samples = 64;
  o.max_channels = 8;
  o.max_devices = 3;
  o.max_points = 8;
  o.max_configs = 3;
  o.max_text_bytes = 256;
  Pair p(o);
  int64_t now = 1'700'000'000'000'000 + in.ConsumeIntegralInRange<int64_t>(0, 1'000'000);
  int snapshots = 0;
  while (in.remaining_bytes() > 0 && p.fed < 300) {
    const int what = in.ConsumeIntegralInRange<int>(0, 15);
    // Structured messages go to their own channel unless this says otherwise.
    const bool any_channel = in.ConsumeIntegralInRange<int>(0, 7) == 0;
    std::string channel = kChannels[in.ConsumeIntegralInRange<size_t>(0, std::size(kChannels) - 1)];
    if (in.ConsumeIntegralInRange<int>(0, 31) == 0) channel = Text(in);
    if (channel == "LCM_SELF_TEST") channel += "_";
    // The receive time and the snapshots' wall time come from this host's
    // clock (the feed's, the server's ticker): they move on, with the odd
    // step back (NTP). Only what is inside a message is hostile.
    now += in.ConsumeIntegralInRange<int64_t>(-2000, 200'000);
    const int64_t rx = now;
    switch (what) {
      case 0:
        p.Bytes(channel, in.ConsumeRandomLengthString(256), rx);
        break;
      case 1: {
        // Any body behind the right fingerprint of the channel's type, so
        // decoding goes past it into the lengths and counts.
        std::string bytes(8, '\0');
        const uint64_t fp = FingerprintOf(channel);
        for (int i = 0; i < 8; ++i)
          bytes[static_cast<size_t>(i)] = static_cast<char>(fp >> (56 - 8 * i));
        p.Bytes(channel, bytes + in.ConsumeRandomLengthString(256), rx);
        break;
      }
      case 2: {
        samara::force_torque_t m{};
        m.utime = Time(in, now);
        m.receive_utime = rx;
        m.sequence = in.ConsumeIntegral<int32_t>();
        m.ft_sequence = in.ConsumeIntegral<int32_t>();
        m.status = in.ConsumeIntegral<int32_t>();
        for (double& v : m.force) v = Value(in);
        for (double& v : m.torque) v = Value(in);
        m.num_gauges = static_cast<int8_t>(in.ConsumeIntegralInRange<int>(0, 7));
        m.gauge_volts.resize(static_cast<size_t>(m.num_gauges));
        for (double& v : m.gauge_volts) v = Value(in);
        p.Message(any_channel ? channel : std::string(samara::channels::kForceTorque),
                  samara::channels::kForceTorque, m, rx);
        break;
      }
      case 3: {
        samara::turntable_state_t m{};
        m.utime = Time(in, now);
        m.receive_utime = rx;
        m.angle_rad = Value(in);
        m.rate_rad_per_s = Value(in);
        m.commanded_rate_rad_per_s = Value(in);
        m.fault_flags = in.ConsumeIntegral<int32_t>();
        p.Message(any_channel ? channel : std::string(samara::channels::kTurntableState),
                  samara::channels::kTurntableState, m, rx);
        break;
      }
      case 4: {
        samara::power_t m{};
        m.utime = Time(in, now);
        m.receive_utime = rx;
        m.sequence = in.ConsumeIntegral<int32_t>();
        m.voltage_V = Value(in);
        m.current_A = Value(in);
        p.Message(any_channel ? channel : std::string(samara::channels::kPower),
                  samara::channels::kPower, m, rx);
        break;
      }
      case 5: {
        samara::supply_state_t m{};
        m.utime = Time(in, now);
        m.receive_utime = rx;
        m.channel = in.ConsumeIntegral<int8_t>();
        m.set_voltage_V = Value(in);
        m.set_current_A = Value(in);
        m.measured_voltage_V = Value(in);
        m.measured_current_A = Value(in);
        m.output_on = in.ConsumeBool();
        p.Message(any_channel ? channel : std::string(samara::channels::kSupplyState),
                  samara::channels::kSupplyState, m, rx);
        break;
      }
      case 6: {
        samara::tachometer_t m{};
        m.utime = Time(in, now);
        m.receive_utime = rx;
        m.omega_rad_per_s = Value(in);
        p.Message(any_channel ? channel : std::string(samara::channels::kTachometer),
                  samara::channels::kTachometer, m, rx);
        break;
      }
      case 7:
      case 8: {
        samara::run_marker_t m{};
        m.utime = Time(in, now);
        m.receive_utime = rx;
        m.step = in.ConsumeIntegralInRange<int32_t>(-2, 40);
        static const char* const kKinds[] = {"wing", "tare", "motor", "prop", "hil", ""};
        m.kind = in.ConsumeBool() ? kKinds[in.ConsumeIntegralInRange<size_t>(0, 5)] : Text(in);
        m.config = in.ConsumeBool() ? "w3_b30" : Text(in);
        m.wing = in.ConsumeBool() ? "w3" : Text(in);
        m.beta_deg = Value(in);
        m.setpoint_rate_rad_per_s = Value(in);
        m.setpoint_voltage_V = Value(in);
        m.phase = static_cast<int8_t>(in.ConsumeIntegralInRange<int>(-1, 4));
        m.session_id = in.ConsumeIntegralInRange<int64_t>(0, 3);
        m.planned_duration_s = Value(in);
        m.planned_steps = in.ConsumeIntegralInRange<int32_t>(-1, 50);
        p.Message(any_channel ? channel : std::string(samara::channels::kRunMarker),
                  samara::channels::kRunMarker, m, rx);
        break;
      }
      case 9: {
        samara::device_status_t m{};
        m.utime = Time(in, now);
        m.device = Text(in);
        m.backend_uri = Text(in);
        m.lifecycle_state = in.ConsumeIntegral<int8_t>();
        m.samples = in.ConsumeIntegral<int64_t>();
        m.dropped = in.ConsumeIntegral<int64_t>();
        m.malformed = in.ConsumeIntegral<int64_t>();
        m.timeouts = in.ConsumeIntegral<int64_t>();
        m.last_fault = Text(in);
        p.Message(any_channel ? channel : std::string(samara::channels::kDeviceStatus),
                  samara::channels::kDeviceStatus, m, rx);
        break;
      }
      case 10: {
        samara::session_info_t m{};
        m.utime = Time(in, now);
        m.session_id = in.ConsumeIntegralInRange<int64_t>(0, 3);
        m.software_version = Text(in);
        m.hostname = Text(in);
        m.pid = in.ConsumeIntegral<int32_t>();
        m.command = Text(in);
        m.rig_name = Text(in);
        m.rig_file_name = Text(in);
        m.rig_file_toml = Text(in, 600);
        m.plan_file_name = Text(in);
        m.plan_toml = Text(in);
        p.Message(any_channel ? channel : std::string(samara::channels::kSession),
                  samara::channels::kSession, m, rx);
        break;
      }
      case 11: {
        samara::log_info_t m{};
        m.utime = Time(in, now);
        m.software_version = Text(in);
        m.hostname = Text(in);
        m.lcm_url = Text(in);
        m.channel_regex = Text(in);
        m.rig_file_name = Text(in);
        m.rig_file_toml = Text(in, 600);
        p.Message(any_channel ? channel : std::string(samara::channels::kLogInfo),
                  samara::channels::kLogInfo, m, rx);
        break;
      }
      case 12: {
        samara::turntable_command_t m{};
        m.utime = Time(in, now);
        m.receive_utime = rx;
        m.rate_rad_per_s = Value(in);
        p.Message(any_channel ? channel : std::string(samara::channels::kTurntableCommand),
                  samara::channels::kTurntableCommand, m, rx);
        break;
      }
      case 13: {
        samara::supply_command_t m{};
        m.utime = Time(in, now);
        m.receive_utime = rx;
        m.channel = in.ConsumeIntegral<int8_t>();
        m.voltage_V = Value(in);
        m.current_limit_A = Value(in);
        m.output_on = in.ConsumeBool();
        p.Message(any_channel ? channel : std::string(samara::channels::kSupplyCommand),
                  samara::channels::kSupplyCommand, m, rx);
        break;
      }
      case 14:
        p.by_message.OnFeedOverflow(channel, in.ConsumeIntegralInRange<uint64_t>(0, 1000));
        p.by_bytes.OnFeedOverflow(
            channel, p.by_message.counters().feed_overflows - p.by_bytes.counters().feed_overflows);
        break;
      default:
        // A few per input: each builds the JSON twice.
        if (++snapshots <= 12)
          Snapshot(p, now + in.ConsumeIntegralInRange<int64_t>(-1000, 100'000));
        break;
    }
  }
  Snapshot(p, now + 1'000'000);
  const auto c = p.by_bytes.counters();
  FUZZ_CHECK(c.messages == p.fed);
  FUZZ_CHECK(c.decode_errors <= c.messages);
  FUZZ_CHECK(p.by_message.counters().messages == p.fed);
  return 0;
}
