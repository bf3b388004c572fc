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
#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "lib/bus/lcm_bus.h"
#include "lib/common/status.h"
#include "lib/logio/event_log.h"

namespace samara::logio {

struct LoggerOptions {
  std::string out_path;
  bool overwrite = false;
  std::string url;                  // "" = bus::DefaultLcmUrl()
  std::string channel_regex = ".*";
  int flush_ms = 100;
  std::string rig_file_name;        // recorded in log_info_t when given
  std::string rig_file_text;
  std::string software_version;     // "" = this library's version and git revision
  size_t max_queue_bytes = size_t{512} << 20;
  int lcm_queue_capacity = 1 << 16;  // LCM's own per-subscription queue
};

struct ChannelStats {
  std::string channel;
  uint64_t messages = 0;         // written to the log
  uint64_t bytes = 0;
  int64_t first_utime = 0, last_utime = 0;  // receive times [µs]
  uint64_t sequence_gaps = 0;    // messages missing according to a `sequence` field
  uint64_t queue_overflows = 0;  // dropped because the writer fell behind
  double mean_rate_hz() const;
};

// Appends recv_buf_size (8 MiB) to a udpm:// URL that does not set it.
std::string WithReceiveBuffer(const std::string& url);

// Messages lost between two sequence numbers, wrap-safe in 32 bits; 0 when
// b does not follow a (a restart or a reordering is not a loss).
uint64_t SequenceGap(int32_t previous, int32_t current);

class Logger {
 public:
  // Creates the file, writes the log_info_t event and starts both threads.
  static Result<std::unique_ptr<Logger>> Start(const LoggerOptions& options);
  ~Logger();
  Logger(const Logger&) = delete;
  Logger& operator=(const Logger&) = delete;

  // Stops receipt, writes everything queued, flushes and closes. The first
  // write error wins; the file keeps what was written before it.
  Status Stop();
  // Not OK once a write failed (the logger then records nothing more).
  Status health() const;

  const std::string& url() const { return url_; }
  const std::string& path() const { return options_.out_path; }
  std::vector<ChannelStats> Snapshot() const;
  // "SAMARA_FT 7001 Hz 0 drop | ..." with rates since the previous call.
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
    bool have_sequence = false;
    int32_t last_sequence = 0;
    uint64_t messages_at_status = 0;
  };

  explicit Logger(const LoggerOptions& options);
  static void OnMessage(const void* rbuf, const char* channel, void* self);
  void ReceiveLoop();
  void WriteLoop();
  void WriteBatch(const Batch& batch);
  void SetError(Status s);

  LoggerOptions options_;
  std::string url_;
  std::unique_ptr<bus::LcmBus> bus_;
  void* subscription_ = nullptr;
  std::unique_ptr<EventLogWriter> writer_;
  std::vector<SequenceField> sequence_fields_;

  std::atomic<bool> receiving_{false};
  std::atomic<bool> writing_{false};
  std::thread receive_thread_, write_thread_;

  std::mutex queue_mutex_;  // guards pending_, queued_bytes_, overflows_
  std::condition_variable queue_cv_;
  Batch pending_;
  std::map<std::string, uint64_t> overflows_;

  mutable std::mutex stats_mutex_;  // guards channels_, error_
  std::map<std::string, ChannelState, std::less<>> channels_;
  Status error_;
  int64_t last_status_utime_ = 0;
  bool stopped_ = false;
};

}  // namespace samara::logio
