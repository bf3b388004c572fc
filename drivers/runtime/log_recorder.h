// The run's event log, written in-process: a MessageSink that hands every
// message the runtime publishes to a writer thread, which writes a standard
// LCM event log (lcm-logplayer and every samara command read it).
//
// Two policies when the disk falls behind: a simulated bench waits for the
// writer (back-pressure: at --time-scale 0 nothing is lost, the simulation
// only runs as fast as the log is written); a real rig's control loop never
// waits on the disk: the queue is large (max_queue_bytes) and what overflows
// it is dropped and counted as lost, per channel.
//
// Durability: the writer flushes (fflush + fdatasync) every flush_ms, so a
// crash loses at most that interval and leaves a readable log (a cut last
// event is skipped by every reader).
//
// A write that fails (disk full, I/O error) ends the recording: failure()
// says so at once, and the runtime that feeds the recorder treats it as a
// fault at its next tick (a run whose log is lost must not go on).
// Replacing an existing log (--force) writes beside it and renames over it
// only when the new log is whole and holds something: a failed or empty
// recording never takes a complete log's place.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <unordered_map>
#include <vector>

#include "drivers/runtime/message_sink.h"
#include "lib/common/status.h"
#include "lib/logio/event_log.h"

namespace samara::runtime {

struct LogRecorderOptions {
  std::string path;
  // Replace an existing file: written beside it (a new file, O_EXCL) and
  // renamed over it when closed without error and with at least one
  // message, so the old log stays whole unless the new one is.
  bool replace = false;
  bool block_when_full = false;  // back-pressure (sim) instead of counting losses (real rig)
  size_t max_queue_bytes = size_t{256} << 20;
  int flush_ms = 500;
};

struct RecordedChannel {
  std::string channel;
  uint64_t messages = 0;  // written to the log
  uint64_t bytes = 0;
  uint64_t lost = 0;  // dropped: the writer fell behind
};

class LogRecorder final : public MessageSink {
 public:
  // FailedPrecondition when the file exists and !replace; the directory must exist.
  static Result<std::unique_ptr<LogRecorder>> Open(const LogRecorderOptions& options);
  // Records through a writer made elsewhere (a descriptor the caller
  // opened); options.path names the log, options.replace is ignored.
  static Result<std::unique_ptr<LogRecorder>> Attach(const LogRecorderOptions& options,
                                                     std::unique_ptr<logio::EventLogWriter> writer);
  ~LogRecorder() override;
  LogRecorder(const LogRecorder&) = delete;
  LogRecorder& operator=(const LogRecorder&) = delete;

  void Write(const std::string& channel, int64_t utime, const uint8_t* data, size_t size) override;

  // Writes everything queued, flushes, closes (and renames into place when
  // replacing, unless it failed, holds nothing or !replace_earlier: a run
  // refused or whose devices never started must not displace a complete
  // log). The first write error wins, naming the file and the system's
  // reason; the file keeps what was written, and an earlier log it was to
  // replace stays as it was.
  Status Close(bool replace_earlier = true);
  Status health() const;
  std::optional<std::string> failure() const override;
  // After Close(): path() holds this recorder's log (false when replacing
  // and the earlier log was kept).
  bool holds_log() const { return holds_log_; }

  const std::string& path() const { return options_.path; }
  uint64_t messages() const;  // written so far
  uint64_t lost() const;      // dropped so far
  std::vector<RecordedChannel> Channels() const;

 private:
  struct Record {
    int64_t utime;
    uint32_t channel;  // index into names_
    uint32_t offset;
    uint32_t size;
  };
  struct Batch {
    std::vector<uint8_t> bytes;
    std::vector<Record> records;
  };

  explicit LogRecorder(const LogRecorderOptions& options);
  void Begin();  // starts the writer thread
  uint32_t ChannelIndex(const std::string& channel);  // producer side
  void WriteLoop();

  LogRecorderOptions options_;
  std::string write_path_;  // options_.path, or a temporary beside it when replacing
  std::unique_ptr<logio::EventLogWriter> writer_;

  // Producer-side channel table (the writer reads names_ under mu_).
  std::unordered_map<std::string, uint32_t> index_;
  const std::string* last_channel_ = nullptr;
  uint32_t last_index_ = 0;

  mutable std::mutex mu_;             // guards everything below
  std::condition_variable data_cv_;   // writer waits for data
  std::condition_variable space_cv_;  // a blocked producer waits for room
  Batch pending_;
  size_t writing_bytes_ = 0;  // bytes the writer holds (counted against the queue)
  std::vector<std::string> names_;
  std::vector<RecordedChannel> counts_;
  uint64_t messages_ = 0;
  uint64_t lost_ = 0;
  Status error_;
  bool stopping_ = false;
  bool closed_ = false;
  bool holds_log_ = false;
  std::atomic<bool> failed_{false};  // error_ is set: read on the control loop without the lock
  std::thread thread_;
};

}  // namespace samara::runtime
