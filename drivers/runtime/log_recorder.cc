#include "drivers/runtime/log_recorder.h"

#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>

namespace samara::runtime {

LogRecorder::LogRecorder(const LogRecorderOptions& options) : options_(options) {}

Result<std::unique_ptr<LogRecorder>> LogRecorder::Open(const LogRecorderOptions& options) {
  std::unique_ptr<LogRecorder> r(new LogRecorder(options));
  std::error_code ec;
  const bool exists = std::filesystem::exists(options.path, ec);
  r->write_path_ = options.path;
  if (exists && options.replace) {
    if (std::filesystem::is_directory(options.path, ec))
      return InvalidArgumentError(options.path + ": is a directory");
    // A new file of its own (O_EXCL): never one that is there already.
    static std::atomic<uint32_t> serial{0};
    r->write_path_ = fmt::format("{}.tmp-{}-{}", options.path, ::getpid(), ++serial);
  }
  Result<std::unique_ptr<logio::EventLogWriter>> w =
      logio::EventLogWriter::Create(r->write_path_, /*overwrite=*/false);
  if (!w.ok()) return w.status();
  r->writer_ = std::move(*w);
  r->Begin();
  return r;
}

Result<std::unique_ptr<LogRecorder>> LogRecorder::Attach(
    const LogRecorderOptions& options, std::unique_ptr<logio::EventLogWriter> writer) {
  if (writer == nullptr) return InvalidArgumentError("no writer");
  std::unique_ptr<LogRecorder> r(new LogRecorder(options));
  r->write_path_ = options.path;
  r->writer_ = std::move(writer);
  r->Begin();
  return r;
}

void LogRecorder::Begin() {
  LogRecorder* r = this;
  r->pending_.bytes.reserve(size_t{1} << 20);
  r->pending_.records.reserve(8192);
  r->thread_ = std::thread([r] { r->WriteLoop(); });
}

LogRecorder::~LogRecorder() { (void)Close(); }

uint32_t LogRecorder::ChannelIndex(const std::string& channel) {
  // The runtime publishes from a few long-lived strings: the pointer
  // usually matches the last one.
  if (&channel == last_channel_) return last_index_;
  auto it = index_.find(channel);
  if (it == index_.end()) {
    std::lock_guard<std::mutex> lock(mu_);
    it = index_.emplace(channel, static_cast<uint32_t>(names_.size())).first;
    names_.push_back(channel);
    counts_.push_back({channel, 0, 0, 0});
  }
  last_channel_ = &channel;
  last_index_ = it->second;
  return it->second;
}

void LogRecorder::Write(const std::string& channel, int64_t utime, const uint8_t* data,
                        size_t size) {
  const uint32_t ch = ChannelIndex(channel);
  std::unique_lock<std::mutex> lock(mu_);
  if (stopping_ || !error_.ok()) return;
  const auto queued = [&] { return pending_.bytes.size() + writing_bytes_; };
  if (queued() + size > options_.max_queue_bytes) {
    if (!options_.block_when_full) {
      ++lost_;
      ++counts_[ch].lost;
      return;
    }
    // Back-pressure: wait for the writer to take the batch (never on a
    // real rig, whose loop must keep feeding the watchdogs).
    space_cv_.wait(lock, [&] {
      return queued() + size <= options_.max_queue_bytes || stopping_ || !error_.ok() ||
             pending_.bytes.empty();
    });
    if (stopping_ || !error_.ok()) return;
  }
  const bool was_empty = pending_.records.empty();
  pending_.records.push_back(
      {utime, ch, static_cast<uint32_t>(pending_.bytes.size()), static_cast<uint32_t>(size)});
  pending_.bytes.insert(pending_.bytes.end(), data, data + size);
  if (was_empty) data_cv_.notify_one();
}

void LogRecorder::WriteLoop() {
  using Clock = std::chrono::steady_clock;
  Batch local;
  local.bytes.reserve(size_t{1} << 20);
  local.records.reserve(8192);
  auto next_flush = Clock::now() + std::chrono::milliseconds(options_.flush_ms);
  std::vector<std::string> names;
  for (;;) {
    bool stop = false;
    {
      std::unique_lock<std::mutex> lock(mu_);
      data_cv_.wait_until(lock, next_flush, [&] { return !pending_.records.empty() || stopping_; });
      std::swap(local, pending_);
      writing_bytes_ = local.bytes.size();
      stop = stopping_ && local.records.empty();
      if (names.size() != names_.size()) names = names_;
    }
    space_cv_.notify_all();
    Status failed;
    std::vector<uint64_t> written(names.size(), 0), bytes(names.size(), 0);
    for (const Record& r : local.records) {
      if (!failed.ok()) break;
      failed = writer_->Write(names[r.channel], r.utime, local.bytes.data() + r.offset, r.size);
      ++written[r.channel];
      bytes[r.channel] += r.size;
    }
    if (failed.ok() && Clock::now() >= next_flush) {
      failed = writer_->Flush();
      next_flush = Clock::now() + std::chrono::milliseconds(options_.flush_ms);
    }
    {
      std::lock_guard<std::mutex> lock(mu_);
      for (size_t i = 0; i < written.size(); ++i) {
        counts_[i].messages += failed.ok() ? written[i] : 0;
        counts_[i].bytes += bytes[i];
        messages_ += failed.ok() ? written[i] : 0;
      }
      if (!failed.ok() && error_.ok()) {
        error_ = failed;
        failed_ = true;
      }
      writing_bytes_ = 0;
      local.bytes.clear();
      local.records.clear();
      if (!error_.ok()) stop = true;
    }
    space_cv_.notify_all();
    if (stop) break;
  }
}

Status LogRecorder::Close(bool replace_earlier) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (closed_) return error_;
    closed_ = true;
    stopping_ = true;
  }
  data_cv_.notify_all();
  space_cv_.notify_all();
  if (thread_.joinable()) thread_.join();
  if (writer_ == nullptr) return error_;  // never opened
  Status s = writer_->Close();
  std::lock_guard<std::mutex> lock(mu_);
  if (!s.ok() && error_.ok()) error_ = s;
  holds_log_ = write_path_ == options_.path;
  if (write_path_ != options_.path) {
    std::error_code ec;
    if (!error_.ok()) {
      // The earlier log is complete; this one is not: both are kept, apart.
      error_ = Status(error_.code(), fmt::format("{}; {} was kept as it was, this run's log is {}",
                                                 error_.message(), options_.path, write_path_));
    } else if (messages_ == 0 || !replace_earlier) {
      std::filesystem::remove(write_path_, ec);  // nothing ran: the earlier log stays
    } else {
      std::filesystem::rename(write_path_, options_.path, ec);
      holds_log_ = !ec;
      if (ec) {
        error_ = DataLossError(fmt::format("{}: cannot rename {} into place: {}", options_.path,
                                           write_path_, ec.message()));
      }
    }
  }
  if (!error_.ok()) failed_ = true;
  return error_;
}

std::optional<std::string> LogRecorder::failure() const {
  if (!failed_.load(std::memory_order_relaxed)) return std::nullopt;
  std::lock_guard<std::mutex> lock(mu_);
  return "recording " + options_.path + " failed: " + error_.message();
}

Status LogRecorder::health() const {
  std::lock_guard<std::mutex> lock(mu_);
  return error_;
}
uint64_t LogRecorder::messages() const {
  std::lock_guard<std::mutex> lock(mu_);
  return messages_;
}
uint64_t LogRecorder::lost() const {
  std::lock_guard<std::mutex> lock(mu_);
  return lost_;
}
std::vector<RecordedChannel> LogRecorder::Channels() const {
  std::lock_guard<std::mutex> lock(mu_);
  return counts_;
}

}  // namespace samara::runtime
