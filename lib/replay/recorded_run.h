// A recorded run read out of an LCM event log: the plain series of
// lib/reduction, split into runs, with who recorded them (session_info_t,
// log_info_t) and everything the reader had to skip. `samara reduce`, the
// replay pipeline and the live campaign runner's own log checks all read
// logs through this, so a log reduces the same way wherever it is read.
//
// What it reads: SAMARA_FT, SAMARA_TURNTABLE_STATE, SAMARA_POWER,
// SAMARA_SUPPLY_STATE, SAMARA_TACH (decoded in place, only the fields a
// reduction uses), SAMARA_RUN_MARKER (also the layouts that predate `kind`
// and `session_id`), SAMARA_SESSION and SAMARA_LOG_INFO. Any other channel
// is counted and skipped; an event on a samara channel that does not decode
// as its type is counted as undecodable; a truncated or corrupt stretch is
// skipped by the event reader with a warning. Samples are put in
// sample-time order per run (devices time-stamp their own samples; a logger
// interleaves channels by arrival).
//
// Runs: a run starts at a REST marker of step −1 (the first rest of a
// schedule) or where the markers' session changes; data between two runs'
// first markers in the log belong to the earlier run.
//
// Two sources on one log are refused (kFailedPrecondition, naming both):
// two sessions whose messages interleave in the log (two rigs publishing on
// one URL at once), or markers without a session id whose schedule goes
// backwards (the same steps from a second, unknown source).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "lib/common/status.h"
#include "lib/logio/event_log.h"
#include "lib/reduction/samples.h"

namespace samara::replay {

// Who published on the URL (session_info_t), as the log recorded it.
struct SessionInfo {
  int64_t session_id = 0;
  std::string software_version;
  std::string hostname;
  int32_t pid = 0;
  std::string command;
  std::string rig_name;
  std::string rig_file_name;
  std::string rig_file_toml;
  std::string plan_file_name;
  std::string plan_toml;
  uint64_t messages = 0;  // session_info_t events
  // Event indices (0-based, in log order) of its first and last message of
  // any kind that names it (session_info_t, run markers).
  uint64_t first_event = 0;
  uint64_t last_event = 0;
  bool announced = false;  // a session_info_t was seen (else only markers named it)
};
// "session 1a2b3c4d5e6f7081 (samara drive of rig 'sim_wing' on host lab1, pid 4242)".
std::string DescribeSession(const SessionInfo& s);

// What `samara log` wrote first (log_info_t).
struct LogInfo {
  std::string software_version;
  std::string hostname;
  std::string lcm_url;
  std::string channel_regex;
  std::string rig_file_name;
  std::string rig_file_toml;
};

struct ChannelCount {
  std::string channel;
  uint64_t events = 0;
  uint64_t bytes = 0;
  uint64_t undecodable = 0;  // on a samara channel, not its samara type
  enum class Use { kRead, kNotNeeded, kForeign } use = Use::kForeign;
};

struct RecordedRun {
  reduction::RunSeries series;
  int64_t session_id = 0;  // 0: the markers carry none
  int session = -1;        // index into RecordedLog::sessions, −1 if not announced
  std::string kind;        // of its markers; "" when they predate `kind`
  std::string config;
  std::string rig_toml;    // the rig file it ran with, "" when the log has none
  std::string rig_source;  // where rig_toml came from, for messages
  std::string plan_toml;
  bool legacy_markers = false;  // markers in a layout that predates kind/session/plan
  uint64_t first_event = 0;     // log index of its first marker
};

struct RecordedLog {
  std::string path;
  uint64_t bytes = 0;
  logio::ReadStats read;               // events, corrupt stretches, truncated tail, warnings
  std::vector<ChannelCount> channels;  // in order of first appearance
  std::vector<SessionInfo> sessions;
  std::optional<LogInfo> log_info;
  // One entry per run; a log without markers gives one run without
  // markers, holding every sample (so the caller can say what was there).
  std::vector<RecordedRun> runs;
  uint64_t duplicate_markers = 0;  // identical markers logged twice, dropped
  std::vector<std::string> notes;  // what was skipped and why, one line each

  uint64_t undecodable() const;
  uint64_t foreign_events() const;
};

// kNotFound: no such file; kInvalidArgument: a directory or not an event
// log; kFailedPrecondition: two sources (see above); kDataLoss: a read
// error. An empty file reads as a log with no events.
Result<RecordedLog> ReadRecordedLog(const std::string& path);

/// What the xz decoder may allocate for a NAME.lcm.xz (ReadRecordedLog's
/// cap): 4x what xz's largest preset (-9, 64 MiB dictionary) needs.
inline constexpr uint64_t kXzMemoryLimitBytes = uint64_t{256} << 20;
/// The whole of an xz-compressed file, decompressed (the recorded campaigns
/// of datasets/campaigns/ ship as NAME.lcm.xz). A file whose header asks
/// the decoder for more than `memory_limit` is refused (kInvalidArgument,
/// naming what it needs and the cap) before anything is decompressed.
Result<std::string> ReadXzFile(const std::string& path,
                               uint64_t memory_limit = kXzMemoryLimitBytes);
// The same from an open reader (a stream, e.g. fmemopen in the fuzzer).
Result<RecordedLog> ReadRecordedLog(logio::EventLogReader* reader);

// The event layouts the fast decoders assume match the lcm-gen types this
// build has (checked once); when one does not, that channel falls back to
// lcm-gen's decoder. Exposed for the test that keeps them in step.
bool FastDecodersMatchLcmTypes();

}  // namespace samara::replay
