// The rolling state behind `samara dashboard`: what the rig is doing now,
// built from the bench's LCM messages one at a time.
//
// Two sides, two kinds of thread:
//  - feeding (OnEncoded / OnMessage): one call per message, from the LCM
//    receive thread of `samara dashboard` or from the publishing thread of a
//    process that has the messages in hand (`samara run --dashboard`). A call
//    decodes, updates counters, the latest values and the plot bins under a
//    short lock, and never waits for a reader: no I/O, no allocation once
//    the buffers are warm.
//  - reading: Update() (the server's ticker, at the event rate) copies what
//    changed, reduces the MEASURE windows that completed, and publishes an
//    immutable Snapshot (its JSON is /api/state and each /api/stream event);
//    HTTP threads only ever take a shared_ptr to the latest one.
//
// Memory is bounded whatever the message rate: plots are decimated into
// fixed time bins (DashboardOptions::bin_s over window_s), the samples kept
// for the live reduction are decimated to a fixed capacity per window, and
// the tables of channels, devices, points and configurations are capped.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "lib/dashboard/live_estimates.h"
#include "lib/reduction/window_reduction.h"
#include "samara/device_status_t.hpp"
#include "samara/force_torque_t.hpp"
#include "samara/log_info_t.hpp"
#include "samara/power_t.hpp"
#include "samara/run_marker_t.hpp"
#include "samara/session_info_t.hpp"
#include "samara/supply_command_t.hpp"
#include "samara/supply_state_t.hpp"
#include "samara/tachometer_t.hpp"
#include "samara/turntable_command_t.hpp"
#include "samara/turntable_state_t.hpp"

namespace samara::dashboard {

struct DashboardOptions {
  double window_s = 60.0;  // plot history, on the messages' clock
  double bin_s = 0.05;     // one plotted mean per bin
  // Samples of one REST or MEASURE window kept for the live reduction, per
  // series (decimated evenly beyond: 2^16 load-cell samples ≈ 3.7 MiB).
  size_t max_window_samples = size_t{1} << 16;
  size_t max_channels = 128;  // more distinct channel names are counted as "(other)"
  size_t max_devices = 64;
  size_t max_points = 1000;  // per configuration
  size_t max_configs = 64;
  size_t max_text_bytes = size_t{1} << 20;  // rig file text kept
  double stale_min_s = 1.0;                 // a sensor channel is stale after max(this, 10 periods)
  double loss_highlight_s = 10.0;           // a channel shows red this long after a loss
  double rate_window_s = 2.0;               // message rates are averaged over this
};

// The campaign around the current run, from a process that runs one
// (`samara run --dashboard`); a plain LCM feed has none. /api/state's
// "campaign_progress".
struct CampaignStatus {
  int run = 0, runs = 0;  // 1-based run of the campaign (plan order), and the plan's runs
  std::string config;
  double elapsed_wall_s = 0.0;  // this invocation
  double eta_wall_s = -1.0;     // the campaign's; < 0: not known yet
};

struct Snapshot {
  uint64_t version = 0;
  int64_t wall_utime = 0;
  std::string json;  // the /api/state body
};

// What the feeding side has counted, for the benchmark and the summary line.
struct FeedCounters {
  uint64_t messages = 0;
  uint64_t decode_errors = 0;   // messages on a samara channel that did not decode
  uint64_t sequence_lost = 0;   // gaps in the sequence fields, all channels
  uint64_t feed_overflows = 0;  // reported by the feed (OnFeedOverflow)
};

class DashboardState {
 public:
  explicit DashboardState(DashboardOptions options = {});
  ~DashboardState();
  DashboardState(const DashboardState&) = delete;
  DashboardState& operator=(const DashboardState&) = delete;

  // --- feeding ---
  // One encoded message as it arrived on `channel`; receive_utime is the
  // host epoch µs of its receipt. Channels are those of lcmtypes/channels.h;
  // any other channel is counted only.
  void OnEncoded(std::string_view channel, const void* data, size_t size, int64_t receive_utime);
  // The same for a message already decoded (in-process publishers): exactly
  // the effect of encoding it and calling OnEncoded.
  void OnMessage(std::string_view channel, const samara::force_torque_t& m, int64_t receive_utime);
  void OnMessage(std::string_view channel, const samara::turntable_state_t& m,
                 int64_t receive_utime);
  void OnMessage(std::string_view channel, const samara::power_t& m, int64_t receive_utime);
  void OnMessage(std::string_view channel, const samara::supply_state_t& m, int64_t receive_utime);
  void OnMessage(std::string_view channel, const samara::tachometer_t& m, int64_t receive_utime);
  void OnMessage(std::string_view channel, const samara::run_marker_t& m, int64_t receive_utime);
  void OnMessage(std::string_view channel, const samara::device_status_t& m, int64_t receive_utime);
  void OnMessage(std::string_view channel, const samara::session_info_t& m, int64_t receive_utime);
  void OnMessage(std::string_view channel, const samara::log_info_t& m, int64_t receive_utime);
  void OnMessage(std::string_view channel, const samara::turntable_command_t& m,
                 int64_t receive_utime);
  void OnMessage(std::string_view channel, const samara::supply_command_t& m,
                 int64_t receive_utime);
  // Messages the feed lost before they reached this state (its own queue).
  void OnFeedOverflow(std::string_view channel, uint64_t messages);
  // The campaign's progress (any thread; cheap: a short lock, no I/O).
  void SetCampaignStatus(const CampaignStatus& status);

  // --- reading ---
  // Builds and publishes the next snapshot at wall time `wall_utime` (host
  // epoch µs): rates, ages, the plot bins completed since the previous one,
  // and the estimates of windows that completed. One caller at a time.
  std::shared_ptr<const Snapshot> Update(int64_t wall_utime);
  std::shared_ptr<const Snapshot> Latest() const;
  // The first snapshot newer than `version`, waiting up to `timeout`;
  // nullptr on timeout or after Close().
  std::shared_ptr<const Snapshot> WaitNewer(uint64_t version,
                                            std::chrono::milliseconds timeout) const;
  // Wakes every WaitNewer (the server is stopping).
  void Close();
  // Every plot bin of the window (the page loads it once, then follows the
  // stream); rebuilt at most once per snapshot.
  std::shared_ptr<const std::string> HistoryJson() const;

  FeedCounters counters() const;
  // The bound on what this state holds (buffers at capacity), in bytes.
  size_t MemoryBoundBytes() const;
  const DashboardOptions& options() const { return options_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  DashboardOptions options_;
};

}  // namespace samara::dashboard
