// LCM event logs (the format of lcm-logger and lcm-logplayer), read as a
// stream so a multi-gigabyte log never has to fit in memory.
//
// Each event is big-endian: u32 sync 0xEDA1DA01, i64 event number, i64
// timestamp [µs], u32 channel length, u32 data length, channel, data.
#pragma once

#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "lib/common/status.h"

namespace samara::logio {

inline constexpr uint32_t kEventSync = 0xEDA1DA01u;
inline constexpr uint32_t kMaxChannelLength = 1000;  // exclusive, as LCM checks
inline constexpr size_t kEventHeaderBytes = 28;

// LCM's own liveness message: every LCM instance on a udpm URL publishes
// one when it starts. It is traffic of the transport, not data: samara
// never logs, exports or reports it as an unknown type.
inline constexpr char kLcmSelfTestChannel[] = "LCM_SELF_TEST";

struct LogEvent {
  int64_t event_number = 0;
  int64_t timestamp_us = 0;
  std::string channel;
  std::vector<uint8_t> data;
};

// One event without a copy: channel and data point into the reader's
// buffer and stay valid until the next call on that reader. Replay reads
// millions of events whose payloads it decodes in place.
struct LogEventView {
  int64_t event_number = 0;
  int64_t timestamp_us = 0;
  std::string_view channel;
  const uint8_t* data = nullptr;
  size_t size = 0;
  uint64_t offset = 0;  // byte offset of the event in the file
};

// What the reader had to skip; the caller decides how loudly to report it.
struct ReadStats {
  uint64_t events = 0;          // good events returned
  uint64_t corrupt_events = 0;  // bad headers or runs of garbage skipped in the middle
  uint64_t skipped_bytes = 0;   // bytes not part of any good event
  bool truncated_tail = false;  // the last event was cut short (a crash mid-write)
  std::vector<std::string> warnings;  // one line each, with byte offsets
};

// Reads events in order, resynchronizing on the sync word after garbage.
class EventLogReader {
 public:
  // Opens a file. NotFound if it cannot be opened; an empty or foreign file
  // opens fine and yields no events (see LooksLikeEventLog()). A regular
  // file is read through a read-only mapping of the size it has now (a log
  // still being written is read up to there).
  static Result<std::unique_ptr<EventLogReader>> Open(const std::string& path);
  // Reads from a stream owned by the caller (e.g. fmemopen in the fuzzer).
  static std::unique_ptr<EventLogReader> FromStream(std::FILE* file, std::string name);
  ~EventLogReader();
  EventLogReader(const EventLogReader&) = delete;
  EventLogReader& operator=(const EventLogReader&) = delete;

  // Fills *event with the next good event: true, or false at the end of the
  // log. An error only for a failing read (EIO), never for bad content.
  Result<bool> Next(LogEvent* event);
  // The same, without copying (see LogEventView).
  Result<bool> Next(LogEventView* event);

  const ReadStats& stats() const { return stats_; }
  const std::string& name() const { return name_; }

 private:
  EventLogReader(std::FILE* file, bool owned, std::string name);
  // Ensures at least n bytes are buffered from pos_ unless the stream ends.
  Status Fill(size_t n);
  size_t Available() const { return end_ - pos_; }
  // Skips to the next sync word at or after pos_ (or to the end).
  Status ScanToSync();
  void Skip(size_t n, const char* why);
  uint64_t Offset() const { return consumed_ + pos_; }

  std::FILE* file_;
  bool owned_;
  std::string name_;
  // [pos_, end_) of data_ holds unread bytes. data_ is the whole file
  // mapped read-only when Open() could map it (no copy of the page cache),
  // else buffer_, compacted only when more bytes are needed and never
  // zero-filled.
  const uint8_t* data_ = nullptr;
  void* map_ = nullptr;
  size_t map_size_ = 0;
  std::unique_ptr<uint8_t[]> buffer_;
  size_t capacity_ = 0;
  size_t end_ = 0;
  size_t pos_ = 0;
  uint64_t consumed_ = 0;  // bytes dropped from the front of buffer_
  bool eof_ = false;
  bool in_garbage_ = false;
  ReadStats stats_;
};

// True if the file starts with an event sync word (an empty file is false).
bool LooksLikeEventLog(const std::string& path);

// Appends events; durable on a bounded interval so a crash loses at most
// that interval and leaves a readable file (a cut last event is skipped by
// the reader).
class EventLogWriter {
 public:
  // FailedPrecondition if the file exists and !overwrite; NotFound /
  // InvalidArgument when it cannot be created (missing or unwritable dir).
  // overwrite truncates in place: for test fixtures and scratch files. A
  // log of record is made by the Logger, which never replaces a file but
  // by an atomic rename.
  static Result<std::unique_ptr<EventLogWriter>> Create(const std::string& path, bool overwrite);
  // Writes to an open, writable `fd`, which it then owns; `path` names it
  // in errors.
  static Result<std::unique_ptr<EventLogWriter>> FromFd(int fd, std::string path);
  ~EventLogWriter();
  EventLogWriter(const EventLogWriter&) = delete;
  EventLogWriter& operator=(const EventLogWriter&) = delete;

  Status Write(std::string_view channel, int64_t timestamp_us, const void* data, size_t size);
  // fflush + fdatasync: what was written so far survives a crash.
  Status Flush();
  Status Close();

  int64_t events_written() const { return next_event_number_; }
  uint64_t bytes_written() const { return bytes_written_; }
  const std::string& path() const { return path_; }

 private:
  EventLogWriter(std::FILE* file, std::string path);
  std::FILE* file_;
  std::string path_;
  std::vector<char> stdio_buffer_;
  int64_t next_event_number_ = 0;
  uint64_t bytes_written_ = 0;
  Status error_;
};

}  // namespace samara::logio
