// The recorder behind `samara log`: subscribes to a channel regex on LCM and
// writes every message, with its receive time, to an LCM event log.
//
// Threads: LCM's handle loop runs on a receive thread whose handler only
// copies the message into an in-memory batch (bounded by max_queue_bytes;
// overflows are counted per channel); a writer thread swaps the batch out,
// writes it, keeps the per-channel counters and flushes (fflush +
// fdatasync) every flush_ms, so disk I/O never delays receipt and a crash
// loses at most flush_ms of data.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "lib/bus/lcm_bus.h"
#include "lib/common/file_io.h"
#include "lib/common/status.h"
#include "lib/logio/event_log.h"

namespace samara::logio {

struct LoggerOptions {
  std::string out_path;
  // Replace an existing out_path. The new log is written beside it (a new
  // file, O_EXCL) and takes its name by an atomic rename when Stop() ends a
  // recording that holds messages and had no error; a failed one is kept
  // under its temporary name and the old file stays as it was. Without it
  // an existing file is refused and the log is created exclusively
  // (O_EXCL), so it can never replace a file.
  bool overwrite = false;
  // A log that received nothing (not one message besides its own
  // SAMARA_LOG_INFO header) is removed by Stop() unless this is set, so the
  // retry is not blocked by a data-less file; see Logger::discarded_empty().
  bool keep_empty_log = false;
  std::string url;                  // "" = bus::DefaultLcmUrl()
  std::string channel_regex = ".*";
  int flush_ms = 100;
  std::string rig_file_name;        // recorded in log_info_t when given
  std::string rig_file_text;
  std::string software_version;     // "" = this library's version and git revision
  size_t max_queue_bytes = size_t{512} << 20;
  int lcm_queue_capacity = 1 << 16;  // LCM's own per-subscription queue
};

// Losses counted from the sequence numbers of one channel, which may carry
// several sources (a device that restarted, a second rig on the URL). Each
// message continues the stream whose number and time it follows; a gap
// counts as lost messages only when that stream's own clock (the messages'
// utime) says that many could have been sent meanwhile: never more than
// 2 x the elapsed time at the stream's rate + 4. A message that continues
// no stream starts one: a restart or a foreign source, counted apart.
class SequenceTracker {
 public:
  void Add(int32_t sequence, int64_t utime_us);
  uint64_t lost() const { return lost_; }
  // Streams started after the first: restarts and foreign sources.
  uint64_t restarts() const { return restarts_; }
  // Messages older than their stream's latest (reordered or duplicated).
  uint64_t late() const { return late_; }
  size_t streams() const { return streams_.size(); }

  static constexpr size_t kMaxStreams = 8;
  static constexpr int32_t kReorderWindow = 64;
  // The largest gap believed without a rate (a stream of one message, or
  // one whose utime does not advance).
  static constexpr int64_t kMaxGapWithoutRate = 16;

 private:
  struct Stream {
    int32_t last_sequence = 0;
    int64_t last_utime = 0;
    int64_t first_utime = 0;
    int64_t steps = 0;  // sequence numbers advanced since the first message
    uint64_t last_used = 0;
  };
  // The number of messages `gap` lost between `s` and a message `dt_us`
  // later is plausible.
  static bool Plausible(const Stream& s, int64_t gap, int64_t dt_us);
  std::vector<Stream> streams_;
  uint64_t lost_ = 0, restarts_ = 0, late_ = 0, clock_ = 0;
};

struct ChannelStats {
  std::string channel;
  uint64_t messages = 0;         // written to the log
  uint64_t bytes = 0;
  int64_t first_utime = 0, last_utime = 0;  // receive times [µs]
  // The messages' own utime (every samara type carries it first after the
  // fingerprint: the rig clock), earliest and latest; rig_clock is false for
  // foreign types, whose rate then comes from the receive times.
  bool rig_clock = false;
  int64_t min_message_utime = 0, max_message_utime = 0;
  uint64_t sequence_gaps = 0;      // messages lost according to a `sequence` field
  uint64_t sequence_restarts = 0;  // sequence jumps no loss explains (restart, 2nd source)
  uint64_t queue_overflows = 0;  // dropped because the writer fell behind
  // Messages per second on the rig clock where there is one, else per
  // second of receive time.
  double mean_rate_hz() const;
};

// A publishing session seen on SAMARA_SESSION (session_info_t).
struct SessionSeen {
  int64_t session_id = 0;
  std::string hostname;
  int32_t pid = 0;
  std::string command;
  std::string rig_name;
  uint64_t announcements = 0;
};

// What the logger heard besides the rig's own session (the first session
// announced on SAMARA_SESSION): LCM carries no sender identity and the
// sample types no session id, so what names a source is flagged here.
struct ForeignSeen {
  uint64_t other_sessions = 0;  // sessions announced after the rig's (listed up to kMaxSessions)
  uint64_t sessions_not_listed = 0;  // announced beyond kMaxSessions: counted only
  uint64_t markers = 0;  // run markers naming a session other than the rig's
  // Command messages (channels ending "_CMD", per channel): the rig acts on
  // none unless external control is on and the command authenticated.
  std::map<std::string, uint64_t, std::less<>> commands;
};

// Appends recv_buf_size (8 MiB) to a udpm:// URL that does not set it.
std::string WithReceiveBuffer(const std::string& url);

// Messages lost between two sequence numbers, wrap-safe in 32 bits; 0 when
// b does not follow a (a restart or a reordering is not a loss).
uint64_t SequenceGap(int32_t previous, int32_t current);

class Logger {
 public:
  // Checks everything first (the URL opens, the channel regex compiles, the
  // output is free and its directory writable), then creates the file,
  // writes the log_info_t event and starts both threads: a failed start
  // leaves no file behind.
  static Result<std::unique_ptr<Logger>> Start(const LoggerOptions& options);
  ~Logger();
  Logger(const Logger&) = delete;
  Logger& operator=(const Logger&) = delete;

  // Stops receipt, writes everything queued, flushes and closes. The first
  // write error wins; the file keeps what was written before it. A log that
  // received nothing is then removed (see LoggerOptions::keep_empty_log).
  Status Stop();
  // Not OK once a write failed (the logger then records nothing more).
  Status health() const;
  // Messages logged so far (the log_info_t header not counted).
  uint64_t messages_logged() const;
  // Stop() removed the log because nothing arrived.
  bool discarded_empty() const { return discarded_empty_; }
  // Seconds since Start().
  double elapsed_s() const;
  // Warnings since the last call, one line each (e.g. a second session
  // publishing on the URL).
  std::vector<std::string> TakeWarnings();
  // Sessions seen on SAMARA_SESSION, in order of first appearance (the
  // rig's first), at most kMaxSessions: a flood of made-up session ids is
  // counted in Foreign().sessions_not_listed, not kept.
  std::vector<SessionSeen> Sessions() const;
  static constexpr size_t kMaxSessions = 64;
  ForeignSeen Foreign() const;
  // Publishes logger_status_t on SAMARA_LOGGER_STATUS once the recording
  // has failed (health() not OK), so the rig being recorded stops; nothing
  // while healthy.
  Status AnnounceFailure();

  const std::string& url() const { return url_; }
  const std::string& path() const { return options_.out_path; }
  std::vector<ChannelStats> Snapshot() const;
  // "SAMARA_FT 7001 Hz 0 lost | ..." with rates since the previous call
  // (rig clock where the type has one).
  std::string StatusLine();
  // The per-channel table printed on exit.
  std::string SummaryTable() const;

 private:
  struct Record {
    int64_t receive_utime;
    uint32_t channel_offset, channel_size, data_offset, data_size;
  };
  struct Batch {
    std::vector<uint8_t> bytes;
    std::vector<Record> records;
  };
  struct SequenceField {
    uint64_t fingerprint;
    size_t offset;  // of the big-endian int32, from the start of the message
  };
  struct ChannelState {
    ChannelStats stats;
    SequenceTracker sequence;
    uint64_t messages_at_status = 0;
    int64_t clock_at_status = 0;  // the channel's clock at the previous status line
    bool status_clock_set = false;
  };

  explicit Logger(const LoggerOptions& options);
  static void OnMessage(const void* rbuf, const char* channel, void* self);
  static void OnSession(const void* rbuf, const char* channel, void* self);
  Status CreateOutput();
  void RemoveEmptyLog();
  void ReplaceOnlyIfWhole();
  // Called with stats_mutex_ held.
  void FlagForeign(std::string_view channel, const uint8_t* data, size_t size);
  void ReceiveLoop();
  void WriteLoop();
  void WriteBatch(const Batch& batch);
  void SetError(Status s);

  LoggerOptions options_;
  std::string url_;
  std::unique_ptr<bus::LcmBus> bus_;
  void* subscription_ = nullptr;
  void* session_subscription_ = nullptr;
  std::unique_ptr<EventLogWriter> writer_;
  // With overwrite of an existing file: the log under a temporary name
  // until Stop(), then renamed over the old file if whole.
  std::unique_ptr<PendingFile> pending_file_;
  bool created_exclusively_ = false;  // out_path was made by this logger (O_EXCL)
  FileIdentity created_identity_;
  bool discarded_empty_ = false;
  std::vector<SequenceField> sequence_fields_;
  std::vector<uint64_t> samara_fingerprints_;  // sorted: types whose utime is the rig clock
  std::chrono::steady_clock::time_point started_;

  std::atomic<bool> receiving_{false};
  std::atomic<bool> writing_{false};
  std::thread receive_thread_, write_thread_;

  std::mutex queue_mutex_;  // guards pending_, queued_bytes_, overflows_
  std::condition_variable queue_cv_;
  Batch pending_;
  std::map<std::string, uint64_t> overflows_;

  mutable std::mutex stats_mutex_;  // guards channels_, error_, sessions_, warnings_
  std::map<std::string, ChannelState, std::less<>> channels_;
  std::vector<SessionSeen> sessions_;
  ForeignSeen foreign_;
  std::vector<std::string> warnings_;
  Status error_;
  int64_t last_status_utime_ = 0;
  bool stopped_ = false;
};

}  // namespace samara::logio
