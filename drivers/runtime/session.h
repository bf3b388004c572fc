// One URL carries one rig. Every session that drives a rig (`samara drive`,
// later `run` and `hil`) announces itself on SAMARA_SESSION with a
// session_info_t (random id, software version, host, pid, rig file) when it
// starts, once a wall-clock second and with every run marker; and before
// anything is configured it listens on its URL for a presence window, so a
// second rig — or an older tool that publishes rig channels without
// announcing itself — is refused before it moves anything.
//
// Two sessions that start within the same window can both pass: nothing is
// published during the window, so that the log of a refused start carries
// no trace of it. The operator starting two rigs within 1.25 s of each
// other is the one case this does not catch.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>

#include "lib/bus/lcm_bus.h"
#include "lib/common/status.h"
#include "samara/session_info_t.hpp"

namespace samara::runtime {

// session_info_t is published at least this often (wall clock, whatever
// the sim's time scale), so a listener that waits longer hears it.
inline constexpr double kSessionHeartbeatS = 1.0;
// Longer than the heartbeat by a margin for a loaded host's scheduling.
inline constexpr double kPresenceWindowS = 1.25;
static_assert(kPresenceWindowS > kSessionHeartbeatS);

// "samara-bench VERSION (git REVISION)", the string `samara log` records
// in log_info_t.
std::string SoftwareVersion();
// Random, 63 bits, never 0 (0 means "unknown" in run_marker_t).
int64_t NewSessionId();
std::string HostName();

// True for the channels a rig publishes (samples, states, markers, status,
// sessions): every SAMARA_* channel except commands (*_CMD), which any
// commander may send, and SAMARA_LOG_INFO.
bool IsRigChannel(const std::string& channel);

// What a session announces besides the rig (the runtime and, between the
// runs of a campaign, the campaign runner publish the same message).
struct SessionSettings {
  int64_t session_id = 0;  // 0: a new random id (NewSessionId)
  std::string plan_file_name;
  std::string plan_toml;   // the resolved plan (geometry inlined), "" when none
  // A simulated session recorded in-process only: pid 0 and the heartbeat
  // on the rig clock, so the same plan and seed give bit-identical logs.
  bool reproducible = false;
};

// session_info_t for a session (utime left 0: the publisher stamps it).
samara::session_info_t MakeSessionInfo(const SessionSettings& settings, const std::string& command,
                                       const std::string& rig_name, const std::string& rig_file_name,
                                       const std::string& rig_file_toml);

struct PresenceOptions {
  double window_s = kPresenceWindowS;
  // Messages of this session (its own id) are not foreign.
  int64_t own_session_id = 0;
  // Ends the wait early (returns OK; the caller sees the request).
  const std::atomic<bool>* stop_requested = nullptr;
};

// Listens on the bus for the window. FAILED_PRECONDITION when another
// session announces itself there (the message names its rig, rig file,
// host, pid and command) or when a rig channel is being published by a
// process that does not announce itself. When rig channels are heard but
// no announcement, the wait goes on for one more heartbeat so the message
// can name the rig. memq:// is in-process: OK at once, no window.
Status CheckUrlIsFree(bus::LcmBus* bus, const PresenceOptions& options);

}  // namespace samara::runtime
