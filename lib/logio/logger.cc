#include "lib/logio/logger.h"

#include <unistd.h>

#include <chrono>
#include <cstring>

#include <fmt/format.h>
#include <lcm/lcm.h>

#include "lcmtypes/channels.h"
#include "lib/logio/lcm_schema.h"
#include "samara/log_info_t.hpp"

namespace samara::logio {
namespace {

int64_t NowUtime() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

size_t FixedSize(Primitive p) {
  switch (p) {
    case Primitive::kInt8: case Primitive::kByte: case Primitive::kBoolean: return 1;
    case Primitive::kInt16: return 2;
    case Primitive::kInt32: case Primitive::kFloat: return 4;
    case Primitive::kInt64: case Primitive::kDouble: return 8;
    case Primitive::kString: return 0;
  }
  return 0;
}

}  // namespace

double ChannelStats::mean_rate_hz() const {
  if (messages < 2 || last_utime <= first_utime) return 0.0;
  return static_cast<double>(messages - 1) * 1e6 / static_cast<double>(last_utime - first_utime);
}

std::string WithReceiveBuffer(const std::string& url) {
  if (url.rfind("udpm://", 0) != 0 || url.find("recv_buf_size=") != std::string::npos) return url;
  return url + (url.find('?') == std::string::npos ? "?" : "&") + "recv_buf_size=8388608";
}

uint64_t SequenceGap(int32_t previous, int32_t current) {
  const int32_t diff = static_cast<int32_t>(static_cast<uint32_t>(current) - static_cast<uint32_t>(previous));
  return diff > 1 ? static_cast<uint64_t>(diff - 1) : 0;
}

Logger::Logger(const LoggerOptions& options) : options_(options) {}

Logger::~Logger() { (void)Stop(); }

Result<std::unique_ptr<Logger>> Logger::Start(const LoggerOptions& options) {
  if (options.flush_ms <= 0) return InvalidArgumentError("--flush-ms must be positive");
  std::unique_ptr<Logger> l(new Logger(options));
  l->url_ = WithReceiveBuffer(options.url.empty() ? bus::DefaultLcmUrl() : options.url);

  // Types with a scalar int32 `sequence` after fixed-size members only: its
  // offset is the same in every message, so the writer reads it directly.
  const LcmTypeRegistry& types = SamaraTypes();
  for (const std::string& name : types.TypeNames()) {
    const LcmStruct& t = *types.Find(name);
    size_t offset = 8;
    for (const LcmMember& m : t.members) {
      if (!m.primitive || !m.dims.empty() || FixedSize(*m.primitive) == 0) break;
      if (m.name == "sequence" && *m.primitive == Primitive::kInt32) {
        l->sequence_fields_.push_back({types.Fingerprint(name), offset});
        break;
      }
      offset += FixedSize(*m.primitive);
    }
  }

  auto writer = EventLogWriter::Create(options.out_path, options.overwrite);
  if (!writer.ok()) return writer.status();
  l->writer_ = std::move(writer).value();

  l->bus_ = std::make_unique<bus::LcmBus>(l->url_);
  if (!l->bus_->ok()) return l->bus_->status();
  lcm_t* lcm = l->bus_->raw().getUnderlyingLCM();

  samara::log_info_t info;
  info.utime = NowUtime();
  info.software_version = options.software_version.empty()
                              ? std::string("samara-bench ") + SAMARA_LOGGER_VERSION + " (git " +
                                    SAMARA_LOGGER_GIT_REVISION + ")"
                              : options.software_version;
  char host[256] = {};
  ::gethostname(host, sizeof host - 1);
  info.hostname = host;
  info.lcm_url = l->url_;
  info.channel_regex = options.channel_regex;
  info.rig_file_name = options.rig_file_name;
  info.rig_file_toml = options.rig_file_text;
  std::vector<uint8_t> encoded(static_cast<size_t>(info.getEncodedSize()));
  info.encode(encoded.data(), 0, static_cast<int>(encoded.size()));
  SAMARA_RETURN_IF_ERROR(l->writer_->Write(channels::kLogInfo, info.utime, encoded.data(), encoded.size()));
  SAMARA_RETURN_IF_ERROR(l->writer_->Flush());

  lcm_subscription_t* sub = lcm_subscribe(
      lcm, options.channel_regex.c_str(),
      [](const lcm_recv_buf_t* rbuf, const char* channel, void* self) {
        OnMessage(rbuf, channel, self);
      },
      l.get());
  if (sub == nullptr) {
    return InvalidArgumentError("cannot subscribe to channel regex '" + options.channel_regex + "'");
  }
  lcm_subscription_set_queue_capacity(sub, options.lcm_queue_capacity);
  l->subscription_ = sub;

  l->receiving_ = true;
  l->writing_ = true;
  l->last_status_utime_ = NowUtime();
  l->write_thread_ = std::thread(&Logger::WriteLoop, l.get());
  l->receive_thread_ = std::thread(&Logger::ReceiveLoop, l.get());
  return l;
}

void Logger::OnMessage(const void* rbuf_void, const char* channel, void* self_void) {
  // Runs on the receive thread: copy and return, nothing else.
  auto* self = static_cast<Logger*>(self_void);
  const auto* rbuf = static_cast<const lcm_recv_buf_t*>(rbuf_void);
  const size_t channel_size = std::strlen(channel);
  std::lock_guard<std::mutex> lock(self->queue_mutex_);
  Batch& b = self->pending_;
  if (b.bytes.size() + channel_size + rbuf->data_size > self->options_.max_queue_bytes) {
    ++self->overflows_[channel];
    return;
  }
  Record r;
  r.receive_utime = rbuf->recv_utime;
  r.channel_offset = static_cast<uint32_t>(b.bytes.size());
  r.channel_size = static_cast<uint32_t>(channel_size);
  b.bytes.insert(b.bytes.end(), channel, channel + channel_size);
  r.data_offset = static_cast<uint32_t>(b.bytes.size());
  r.data_size = rbuf->data_size;
  const auto* data = static_cast<const uint8_t*>(rbuf->data);
  b.bytes.insert(b.bytes.end(), data, data + rbuf->data_size);
  b.records.push_back(r);
}

void Logger::ReceiveLoop() {
  lcm_t* lcm = bus_->raw().getUnderlyingLCM();
  while (receiving_.load(std::memory_order_relaxed)) {
    if (lcm_handle_timeout(lcm, 50) < 0) {
      SetError(UnavailableError("LCM receive failed on " + url_));
      return;
    }
  }
}

void Logger::SetError(Status s) {
  std::lock_guard<std::mutex> lock(stats_mutex_);
  if (error_.ok()) error_ = std::move(s);
}

Status Logger::health() const {
  std::lock_guard<std::mutex> lock(stats_mutex_);
  return error_;
}

void Logger::WriteBatch(const Batch& batch) {
  if (!health().ok()) return;
  for (const Record& r : batch.records) {
    std::string_view channel(reinterpret_cast<const char*>(batch.bytes.data() + r.channel_offset),
                             r.channel_size);
    const uint8_t* data = batch.bytes.data() + r.data_offset;
    Status s = writer_->Write(channel, r.receive_utime, data, r.data_size);
    if (!s.ok()) {
      SetError(s);
      return;
    }
  }
  std::lock_guard<std::mutex> lock(stats_mutex_);
  for (const Record& r : batch.records) {
    std::string_view channel(reinterpret_cast<const char*>(batch.bytes.data() + r.channel_offset),
                             r.channel_size);
    auto it = channels_.find(channel);
    if (it == channels_.end()) {
      it = channels_.emplace(std::string(channel), ChannelState{}).first;
      it->second.stats.channel = std::string(channel);
      it->second.stats.first_utime = r.receive_utime;
    }
    ChannelState& c = it->second;
    ++c.stats.messages;
    c.stats.bytes += r.data_size;
    c.stats.last_utime = r.receive_utime;
    if (r.data_size < 8) continue;
    const uint8_t* data = batch.bytes.data() + r.data_offset;
    uint64_t fp = 0;
    for (int i = 0; i < 8; ++i) fp = (fp << 8) | data[i];
    for (const SequenceField& f : sequence_fields_) {
      if (f.fingerprint != fp || r.data_size < f.offset + 4) continue;
      const uint8_t* p = data + f.offset;
      int32_t seq = static_cast<int32_t>((uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) |
                                         (uint32_t{p[2]} << 8) | uint32_t{p[3]});
      if (c.have_sequence) c.stats.sequence_gaps += SequenceGap(c.last_sequence, seq);
      c.have_sequence = true;
      c.last_sequence = seq;
    }
  }
}

void Logger::WriteLoop() {
  Batch work;
  auto last_flush = std::chrono::steady_clock::now();
  const auto flush_interval = std::chrono::milliseconds(options_.flush_ms);
  for (;;) {
    bool last_round;
    {
      std::unique_lock<std::mutex> lock(queue_mutex_);
      queue_cv_.wait_for(lock, std::chrono::milliseconds(5));
      last_round = !writing_.load();
      std::swap(work, pending_);
      for (auto& [channel, n] : overflows_) {
        std::lock_guard<std::mutex> slock(stats_mutex_);
        auto it = channels_.find(channel);
        if (it == channels_.end()) {
          it = channels_.emplace(channel, ChannelState{}).first;
          it->second.stats.channel = channel;
        }
        it->second.stats.queue_overflows += n;
      }
      overflows_.clear();
    }
    WriteBatch(work);
    work.bytes.clear();
    work.records.clear();
    auto now = std::chrono::steady_clock::now();
    if (last_round || now - last_flush >= flush_interval) {
      if (health().ok()) {
        Status s = writer_->Flush();
        if (!s.ok()) SetError(s);
      }
      last_flush = now;
    }
    if (last_round) return;
  }
}

Status Logger::Stop() {
  if (stopped_) return health();
  stopped_ = true;
  receiving_ = false;
  if (receive_thread_.joinable()) receive_thread_.join();
  if (subscription_ != nullptr) {
    lcm_unsubscribe(bus_->raw().getUnderlyingLCM(), static_cast<lcm_subscription_t*>(subscription_));
    subscription_ = nullptr;
  }
  writing_ = false;
  queue_cv_.notify_all();
  if (write_thread_.joinable()) write_thread_.join();
  if (writer_ != nullptr) {
    Status s = writer_->Close();
    if (!s.ok()) SetError(s);
  }
  return health();
}

std::vector<ChannelStats> Logger::Snapshot() const {
  std::lock_guard<std::mutex> lock(stats_mutex_);
  std::vector<ChannelStats> out;
  for (const auto& [name, c] : channels_) out.push_back(c.stats);
  return out;
}

std::string Logger::StatusLine() {
  const int64_t now = NowUtime();
  std::lock_guard<std::mutex> lock(stats_mutex_);
  const double dt_s = std::max(1e-6, static_cast<double>(now - last_status_utime_) * 1e-6);
  last_status_utime_ = now;
  std::string line;
  uint64_t total = 0;
  for (auto& [name, c] : channels_) {
    const double rate = static_cast<double>(c.stats.messages - c.messages_at_status) / dt_s;
    c.messages_at_status = c.stats.messages;
    total += c.stats.messages;
    if (!line.empty()) line += " | ";
    line += fmt::format("{} {} ({:.0f} Hz, {} drop)", name, c.stats.messages, rate,
                        c.stats.sequence_gaps + c.stats.queue_overflows);
  }
  if (line.empty()) line = "no messages yet";
  return fmt::format("samara log: {} messages: {}", total, line);
}

std::string Logger::SummaryTable() const {
  std::vector<ChannelStats> stats = Snapshot();
  size_t width = 7;
  for (const ChannelStats& s : stats) width = std::max(width, s.channel.size());
  std::string out = fmt::format("{:<{}}  {:>10}  {:>10}  {:>12}  {:>10}  {:>10}\n", "channel", width,
                                "messages", "rate_Hz", "bytes", "seq_drops", "overflows");
  uint64_t messages = 0, drops = 0, overflows = 0;
  for (const ChannelStats& s : stats) {
    out += fmt::format("{:<{}}  {:>10}  {:>10.1f}  {:>12}  {:>10}  {:>10}\n", s.channel, width,
                       s.messages, s.mean_rate_hz(), s.bytes, s.sequence_gaps, s.queue_overflows);
    messages += s.messages;
    drops += s.sequence_gaps;
    overflows += s.queue_overflows;
  }
  out += fmt::format("{:<{}}  {:>10}  {:>10}  {:>12}  {:>10}  {:>10}\n", "total", width, messages, "",
                     "", drops, overflows);
  return out;
}

}  // namespace samara::logio
