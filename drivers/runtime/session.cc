#include "drivers/runtime/session.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <limits>
#include <map>
#include <random>
#include <vector>

#include <fmt/format.h>

#include "lcmtypes/channels.h"
#include "lib/logio/lcm_decode.h"

namespace samara::runtime {

std::string SoftwareVersion() {
  return std::string("samara-bench ") + SAMARA_RUNTIME_VERSION + " (git " + SAMARA_RUNTIME_GIT_REVISION + ")";
}

int64_t NewSessionId() {
  std::random_device rd;
  std::uniform_int_distribution<int64_t> dist(1, std::numeric_limits<int64_t>::max());
  std::mt19937_64 gen((static_cast<uint64_t>(rd()) << 32) ^ rd() ^
                      static_cast<uint64_t>(std::chrono::steady_clock::now().time_since_epoch().count()) ^
                      static_cast<uint64_t>(::getpid()));
  return dist(gen);
}

std::string HostName() {
  char host[256] = {};
  if (::gethostname(host, sizeof host - 1) != 0) return "unknown";
  return host;
}

bool IsRigChannel(const std::string& channel) {
  if (channel.rfind("SAMARA_", 0) != 0) return false;
  if (channel == channels::kLogInfo) return false;
  return !(channel.size() >= 4 && channel.compare(channel.size() - 4, 4, "_CMD") == 0);
}

samara::session_info_t MakeSessionInfo(const SessionSettings& settings, const std::string& command,
                                       const std::string& rig_name, const std::string& rig_file_name,
                                       const std::string& rig_file_toml) {
  samara::session_info_t m;
  m.utime = 0;
  m.session_id = settings.session_id != 0 ? settings.session_id : NewSessionId();
  m.software_version = SoftwareVersion();
  m.hostname = HostName();
  m.pid = settings.reproducible ? 0 : static_cast<int32_t>(::getpid());
  m.command = command;
  m.rig_name = rig_name;
  m.rig_file_name = rig_file_name;
  m.rig_file_toml = rig_file_toml;
  m.plan_file_name = settings.plan_file_name;
  m.plan_toml = settings.plan_toml;
  return m;
}

namespace {

struct Heard {
  int64_t own_session_id = 0;
  std::map<int64_t, samara::session_info_t> sessions;  // by id, in the order of ids
  std::vector<int64_t> session_order;                   // first heard first
  std::map<std::string, uint64_t> unannounced;          // rig channel → messages
  uint64_t undecodable_sessions = 0;

  static void Handle(const lcm::ReceiveBuffer* rb, const std::string& channel, Heard* self) {
    if (!IsRigChannel(channel)) return;
    if (channel == channels::kSession) {
      samara::session_info_t m;
      // Not m.decode(): it throws (or worse) on a hostile string length.
      if (logio::DecodeLcm(m, rb->data, rb->data_size) < 0) {
        ++self->undecodable_sessions;
        ++self->unannounced[channel];
        return;
      }
      if (m.session_id == self->own_session_id) return;
      if (self->sessions.emplace(m.session_id, m).second) self->session_order.push_back(m.session_id);
      return;
    }
    ++self->unannounced[channel];
  }
};

std::string Describe(const samara::session_info_t& s) {
  return fmt::format("rig '{}' ({}) on host {}, pid {}, `samara {}`, {}, session {:016x}", s.rig_name,
                     s.rig_file_name, s.hostname, s.pid, s.command, s.software_version, s.session_id);
}

}  // namespace

Status CheckUrlIsFree(bus::LcmBus* bus, const PresenceOptions& options) {
  if (bus == nullptr || !bus->ok()) return bus == nullptr ? InvalidArgumentError("no LCM bus") : bus->status();
  if (bus->url().rfind("memq://", 0) == 0) return Status::Ok();
  Heard heard;
  heard.own_session_id = options.own_session_id;
  lcm::Subscription* sub = bus->raw().subscribeFunction("SAMARA_.*", &Heard::Handle, &heard);
  if (sub == nullptr) return UnavailableError(bus->url() + ": cannot listen for other sessions");
  sub->setQueueCapacity(100000);

  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  auto deadline = start + std::chrono::microseconds(static_cast<int64_t>(options.window_s * 1e6));
  bool extended = false;
  Status failure;
  for (;;) {
    if (options.stop_requested != nullptr && options.stop_requested->load()) break;
    if (!heard.session_order.empty()) break;  // named: no need to wait longer
    auto now = Clock::now();
    if (now >= deadline) {
      if (heard.unannounced.empty() || extended) break;
      // Rig channels but no announcement yet: a session's heartbeat may be
      // a moment late on a loaded host; wait for one to name the rig.
      deadline = now + std::chrono::microseconds(static_cast<int64_t>(kSessionHeartbeatS * 1e6 + 250000));
      extended = true;
      continue;
    }
    const auto left_ms = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - now).count();
    Result<int> n = bus->HandleFor(static_cast<int>(std::clamp<int64_t>(left_ms, 1, 50)));
    if (!n.ok()) {
      failure = n.status();
      break;
    }
  }
  // Whatever arrived by now is counted too.
  for (int i = 0; i < 10000; ++i) {
    Result<int> n = bus->HandleFor(0);
    if (!n.ok() || *n == 0) break;
  }
  bus->raw().unsubscribe(sub);
  if (!failure.ok()) return failure;

  const std::string advice =
      "one URL carries one rig: stop it, choose another --url, or pass --allow-shared-url to share it";
  if (!heard.session_order.empty()) {
    std::string who = Describe(heard.sessions.at(heard.session_order.front()));
    for (size_t i = 1; i < heard.session_order.size(); ++i) {
      who += "; and " + Describe(heard.sessions.at(heard.session_order[i]));
    }
    return FailedPreconditionError(fmt::format("{} already carries a rig: {}; {}", bus->url(), who, advice));
  }
  if (!heard.unannounced.empty()) {
    std::string channels;
    for (const auto& [channel, n] : heard.unannounced) {
      channels += fmt::format("{}{} ({} message{})", channels.empty() ? "" : ", ", channel, n, n == 1 ? "" : "s");
    }
    return FailedPreconditionError(fmt::format(
        "{}: rig channels are being published there by a process that does not announce itself "
        "(an older samara or another tool): {}; {}",
        bus->url(), channels, advice));
  }
  return Status::Ok();
}

}  // namespace samara::runtime
