#include "lib/logio/logger.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>

#include <fmt/format.h>
#include <lcm/lcm.h>

#include "lcmtypes/channels.h"
#include "lib/logio/big_endian.h"
#include "lib/logio/lcm_decode.h"
#include "lib/logio/lcm_schema.h"
#include "samara/log_info_t.hpp"
#include "samara/logger_status_t.hpp"
#include "samara/run_marker_t.hpp"
#include "samara/session_info_t.hpp"

namespace samara::logio {
namespace {

// A symbolic link at the output is refused, not followed, --force or not:
// one planted there would have the log written over what it points to. A
// link to a stream (/dev/stdout, a FIFO) is written as the stream it is.
Status RefuseLinkToFile(const std::string& path) {
  struct stat link {};
  if (::lstat(path.c_str(), &link) != 0 || !S_ISLNK(link.st_mode)) return Status::Ok();
  const std::optional<FileIdentity> target = IdentifyFile(path);
  if (target && !target->regular && !target->directory) return Status::Ok();
  return InvalidArgumentError(path +
                              ": is a symbolic link; a log is never written through one (remove "
                              "it, or name the file it points to)");
}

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

// LCM reports a bad URL or channel regex only on stderr, returning NULL;
// its words are taken into the one error line instead of a second line.
class StderrCapture {
 public:
  StderrCapture() {
    std::fflush(stderr);
    file_ = std::tmpfile();
    saved_ = ::dup(STDERR_FILENO);
    if (file_ != nullptr && saved_ >= 0) ::dup2(::fileno(file_), STDERR_FILENO);
  }
  ~StderrCapture() { (void)Finish(); }
  // What was said, on one line; stderr restored.
  std::string Finish() {
    if (saved_ < 0) return text_;
    std::fflush(stderr);
    ::dup2(saved_, STDERR_FILENO);
    ::close(saved_);
    saved_ = -1;
    if (file_ == nullptr) return text_;
    std::rewind(file_);
    char buffer[512];
    size_t n;
    while ((n = std::fread(buffer, 1, sizeof buffer, file_)) > 0 && text_.size() < 2000) {
      text_.append(buffer, n);
    }
    std::fclose(file_);
    file_ = nullptr;
    for (char& c : text_) {
      if (c == '\n' || c == '\r') c = ' ';
    }
    while (!text_.empty() && text_.back() == ' ') text_.pop_back();
    return text_;
  }

 private:
  std::FILE* file_ = nullptr;
  int saved_ = -1;
  std::string text_;
};

std::string DescribeSession(const SessionSeen& s) {
  return fmt::format("session {:016x}: samara {} of rig '{}' on host {}, pid {}",
                     static_cast<uint64_t>(s.session_id), s.command.empty() ? "?" : s.command,
                     s.rig_name, s.hostname, s.pid);
}

}  // namespace

// ------------------------------------------------------------ sequences

bool SequenceTracker::Plausible(const Stream& s, int64_t gap, int64_t dt_us) {
  if (dt_us < 0) return false;
  const int64_t span_us = s.last_utime - s.first_utime;
  if (s.steps <= 0 || span_us <= 0) return gap <= kMaxGapWithoutRate;
  // Steps the stream's own clock allows in dt: its mean period over its life.
  const double expected =
      static_cast<double>(dt_us) * static_cast<double>(s.steps) / static_cast<double>(span_us);
  return static_cast<double>(gap) <= 2.0 * expected + 4.0;
}

void SequenceTracker::Add(int32_t sequence, int64_t utime_us) {
  ++clock_;
  Stream* best = nullptr;
  int64_t best_d = 0;
  bool late = false;
  for (Stream& s : streams_) {
    const int64_t d = static_cast<int32_t>(static_cast<uint32_t>(sequence) -
                                           static_cast<uint32_t>(s.last_sequence));
    if (d >= 1 && Plausible(s, d - 1, utime_us - s.last_utime)) {
      if (best == nullptr || d < best_d) {
        best = &s;
        best_d = d;
      }
    } else if (d <= 0 && d > -kReorderWindow && utime_us <= s.last_utime) {
      late = true;  // reordered or repeated: not a loss, not a new source
    }
  }
  if (best != nullptr) {
    lost_ += static_cast<uint64_t>(best_d - 1);
    best->steps += best_d;
    best->last_sequence = sequence;
    best->last_utime = utime_us;
    best->last_used = clock_;
    return;
  }
  if (late) {
    ++late_;
    return;
  }
  if (!streams_.empty()) ++restarts_;
  if (streams_.size() >= kMaxStreams) {
    auto oldest = std::min_element(
        streams_.begin(), streams_.end(),
        [](const Stream& a, const Stream& b) { return a.last_used < b.last_used; });
    streams_.erase(oldest);
  }
  Stream s;
  s.last_sequence = sequence;
  s.last_utime = utime_us;
  s.first_utime = utime_us;
  s.last_used = clock_;
  streams_.push_back(s);
}

// ------------------------------------------------------------ logger

double ChannelStats::mean_rate_hz() const {
  if (messages < 2) return 0.0;
  if (rig_clock && max_message_utime > min_message_utime) {
    return static_cast<double>(messages - 1) * 1e6 /
           static_cast<double>(max_message_utime - min_message_utime);
  }
  if (last_utime <= first_utime) return 0.0;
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
  const std::string& out = options.out_path;
  if (out.empty()) return InvalidArgumentError("no output file given");
  std::unique_ptr<Logger> l(new Logger(options));
  l->url_ = WithReceiveBuffer(options.url.empty() ? bus::DefaultLcmUrl() : options.url);
  l->started_ = std::chrono::steady_clock::now();

  // 1. The output: free (or to be replaced), in a writable directory. The
  // creation below is exclusive anyway; this only fails early.
  if (std::optional<FileIdentity> id = IdentifyFile(out); id && id->directory) {
    return InvalidArgumentError(out + ": is a directory");
  }
  SAMARA_RETURN_IF_ERROR(RefuseLinkToFile(out));
  if (!options.overwrite && NameExists(out)) return ExistsError(out);
  const std::string dir = DirectoryOf(out);
  if (std::optional<FileIdentity> d = IdentifyFile(dir); !d || !d->directory) {
    return NotFoundError(
        fmt::format("{}: cannot create a file in '{}': the directory does not exist", out, dir));
  }
  if (::access(dir.c_str(), W_OK) != 0) {
    return InvalidArgumentError(
        fmt::format("{}: cannot write in '{}': {}", out, dir, std::strerror(errno)));
  }

  // 2. The URL opens.
  {
    StderrCapture said;
    l->bus_ = std::make_unique<bus::LcmBus>(l->url_);
    const std::string lcm_said = said.Finish();
    if (!l->bus_->ok()) {
      return UnavailableError(l->bus_->status().message() +
                              (lcm_said.empty() ? "" : " (LCM: " + lcm_said + ")"));
    }
  }
  lcm_t* lcm = l->bus_->raw().getUnderlyingLCM();

  // 3. The channel regex compiles (LCM anchors it and compiles it when
  // subscribing). Messages wait in LCM's queue until the receive thread runs.
  {
    StderrCapture said;
    auto* sub = lcm_subscribe(
        lcm, options.channel_regex.c_str(),
        [](const lcm_recv_buf_t* rbuf, const char* channel, void* self) {
          OnMessage(rbuf, channel, self);
        },
        l.get());
    std::string lcm_said = said.Finish();
    if (sub == nullptr) {
      if (const auto colon = lcm_said.find("lcm_subscribe: "); colon == 0)
        lcm_said = lcm_said.substr(15);
      return InvalidArgumentError(fmt::format("--channel '{}' is not a valid regular expression{}",
                                              options.channel_regex,
                                              lcm_said.empty() ? "" : ": " + lcm_said));
    }
    lcm_subscription_set_queue_capacity(sub, options.lcm_queue_capacity);
    l->subscription_ = sub;
  }
  // Who publishes on the URL, whatever the regex records.
  auto* session_sub = lcm_subscribe(
      lcm, channels::kSession,
      [](const lcm_recv_buf_t* rbuf, const char* channel, void* self) {
        OnSession(rbuf, channel, self);
      },
      l.get());
  if (session_sub != nullptr) lcm_subscription_set_queue_capacity(session_sub, 1000);
  l->session_subscription_ = session_sub;

  // Types with a scalar int32 `sequence` after fixed-size members only: its
  // offset is the same in every message, so the writer reads it directly.
  const LcmTypeRegistry& types = SamaraTypes();
  for (const std::string& name : types.TypeNames()) {
    const LcmStruct& t = *types.Find(name);
    l->samara_fingerprints_.push_back(types.Fingerprint(name));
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
  std::sort(l->samara_fingerprints_.begin(), l->samara_fingerprints_.end());

  // 4. Only now the file, and its header.
  SAMARA_RETURN_IF_ERROR(l->CreateOutput());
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
  Status header = l->writer_->Write(channels::kLogInfo, info.utime, encoded.data(), encoded.size());
  if (header.ok()) header = l->writer_->Flush();
  if (!header.ok()) {
    l->RemoveEmptyLog();  // a failed start leaves no stub
    return header;
  }

  l->receiving_ = true;
  l->writing_ = true;
  l->last_status_utime_ = NowUtime();
  l->write_thread_ = std::thread(&Logger::WriteLoop, l.get());
  l->receive_thread_ = std::thread(&Logger::ReceiveLoop, l.get());
  return l;
}

Status Logger::CreateOutput() {
  const std::string& path = options_.out_path;
  const std::optional<FileIdentity> existing = IdentifyFile(path);
  int fd = -1;
  if (existing && !existing->regular) {
    // A device or FIFO: a stream with nothing to replace.
    fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
    if (fd < 0)
      return InvalidArgumentError(fmt::format("{}: cannot open: {}", path, std::strerror(errno)));
  } else if (Status link = RefuseLinkToFile(path); !link.ok()) {
    return link;
  } else if (options_.overwrite && NameExists(path)) {
    Result<PendingFile> pending = PendingFile::Create(path);
    if (!pending.ok()) return pending.status();
    fd = ::dup(pending->fd());
    if (fd < 0) return InternalError(fmt::format("{}: dup failed: {}", path, std::strerror(errno)));
    pending_file_ = std::make_unique<PendingFile>(std::move(pending).value());
  } else {
    fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
    if (fd < 0) {
      const int err = errno;
      if (err == EEXIST) return ExistsError(path);
      if (err == ENOENT)
        return NotFoundError(
            fmt::format("{}: cannot create a file in '{}': the directory does not exist", path,
                        DirectoryOf(path)));
      return InvalidArgumentError(fmt::format("{}: cannot create: {}", path, std::strerror(err)));
    }
    struct stat info{};
    ::fstat(fd, &info);
    created_exclusively_ = true;
    created_identity_.device = static_cast<uint64_t>(info.st_dev);
    created_identity_.inode = static_cast<uint64_t>(info.st_ino);
  }
  auto writer = EventLogWriter::FromFd(fd, path);
  if (!writer.ok()) return writer.status();
  writer_ = std::move(writer).value();
  return Status::Ok();
}

void Logger::RemoveEmptyLog() {
  if (writer_ != nullptr) (void)writer_->Close();
  if (pending_file_ != nullptr && !pending_file_->published()) {
    pending_file_->Discard();  // the file it would have replaced stays as it was
    pending_file_.reset();
    discarded_empty_ = true;
  }
  if (created_exclusively_) {
    // Only the file this logger made, not one put in its place meanwhile.
    if (std::optional<FileIdentity> id = IdentifyFile(options_.out_path);
        id && *id == created_identity_) {
      ::unlink(options_.out_path.c_str());
      discarded_empty_ = true;
    }
    created_exclusively_ = false;
  }
}

void Logger::OnMessage(const void* rbuf_void, const char* channel, void* self_void) {
  // Runs on the receive thread: copy and return, nothing else.
  if (std::strcmp(channel, kLcmSelfTestChannel) == 0) return;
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

void Logger::OnSession(const void* rbuf_void, const char*, void* self_void) {
  // About once a second per session: decoding here costs nothing.
  auto* self = static_cast<Logger*>(self_void);
  const auto* rbuf = static_cast<const lcm_recv_buf_t*>(rbuf_void);
  samara::session_info_t m;
  // Not m.decode(): it throws (or worse) on a hostile string length.
  if (DecodeLcm(m, rbuf->data, rbuf->data_size) < 0) return;
  std::lock_guard<std::mutex> lock(self->stats_mutex_);
  for (SessionSeen& s : self->sessions_) {
    if (s.session_id == m.session_id) {
      ++s.announcements;
      return;
    }
  }
  if (self->sessions_.size() >= kMaxSessions) {
    if (self->foreign_.sessions_not_listed++ == 0) {
      self->warnings_.push_back(
          fmt::format("more than {} sessions publish on {}: the ones after are counted, not listed",
                      kMaxSessions, self->url_));
    }
    ++self->foreign_.other_sessions;
    return;
  }
  SessionSeen seen{m.session_id, m.hostname, m.pid, m.command, m.rig_name, 1};
  if (!self->sessions_.empty()) {
    ++self->foreign_.other_sessions;
    self->warnings_.push_back(
        fmt::format("{} sessions publish on {}: {} is new beside {}; the log mixes their messages",
                    self->sessions_.size() + 1, self->url_, DescribeSession(seen),
                    DescribeSession(self->sessions_.front())));
  }
  self->sessions_.push_back(std::move(seen));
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
  if (!health().ok() || batch.records.empty()) return;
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
    FlagForeign(channel, batch.bytes.data() + r.data_offset, r.data_size);
    ++c.stats.messages;
    c.stats.bytes += r.data_size;
    c.stats.last_utime = r.receive_utime;
    if (r.data_size < 16) continue;
    const uint8_t* data = batch.bytes.data() + r.data_offset;
    const uint64_t fp = LoadBigU64(data);
    if (!std::binary_search(samara_fingerprints_.begin(), samara_fingerprints_.end(), fp)) continue;
    const auto utime = static_cast<int64_t>(LoadBigU64(data + 8));
    if (!c.stats.rig_clock) {
      c.stats.rig_clock = true;
      c.stats.min_message_utime = c.stats.max_message_utime = utime;
    }
    c.stats.min_message_utime = std::min(c.stats.min_message_utime, utime);
    c.stats.max_message_utime = std::max(c.stats.max_message_utime, utime);
    for (const SequenceField& f : sequence_fields_) {
      if (f.fingerprint != fp || r.data_size < f.offset + 4) continue;
      const uint8_t* p = data + f.offset;
      const int32_t seq = LoadBigI32(p);
      c.sequence.Add(seq, utime);
      c.stats.sequence_gaps = c.sequence.lost();
      c.stats.sequence_restarts = c.sequence.restarts();
    }
  }
}

void Logger::FlagForeign(std::string_view channel, const uint8_t* data, size_t size) {
  constexpr std::string_view kCommandSuffix = "_CMD";
  if (channel.size() > kCommandSuffix.size() &&
      channel.substr(channel.size() - kCommandSuffix.size()) == kCommandSuffix) {
    auto it = foreign_.commands.find(channel);
    if (it == foreign_.commands.end()) {
      // Bounded like the sessions: channel names are the sender's to choose.
      if (foreign_.commands.size() >= kMaxSessions) return;
      it = foreign_.commands.emplace(std::string(channel), 0).first;
    }
    ++it->second;
    return;
  }
  if (channel != channels::kRunMarker || sessions_.empty()) return;
  samara::run_marker_t m;
  // A few per run: decoding costs nothing. Markers without a session id
  // (older publishers) name no one.
  if (DecodeLcm(m, data, size) < 0 || m.session_id == 0) return;
  if (m.session_id != sessions_.front().session_id) ++foreign_.markers;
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
  if (bus_ != nullptr) {
    lcm_t* lcm = bus_->raw().getUnderlyingLCM();
    if (subscription_ != nullptr)
      lcm_unsubscribe(lcm, static_cast<lcm_subscription_t*>(subscription_));
    if (session_subscription_ != nullptr) {
      lcm_unsubscribe(lcm, static_cast<lcm_subscription_t*>(session_subscription_));
    }
  }
  subscription_ = session_subscription_ = nullptr;
  writing_ = false;
  queue_cv_.notify_all();
  if (write_thread_.joinable()) write_thread_.join();
  if (writer_ != nullptr) {
    Status s = writer_->Close();
    if (!s.ok()) SetError(s);
  }
  if (!options_.keep_empty_log && messages_logged() == 0) RemoveEmptyLog();
  ReplaceOnlyIfWhole();
  return health();
}

// With overwrite of an existing file: the new log takes its name only now,
// whole; a recording that failed never replaces a complete log.
void Logger::ReplaceOnlyIfWhole() {
  if (pending_file_ == nullptr || pending_file_->published()) return;
  const Status h = health();
  if (!h.ok()) {
    const std::string kept = pending_file_->KeepAsTemporary();
    std::lock_guard<std::mutex> lock(stats_mutex_);
    error_ = Status(error_.code(), fmt::format("{}; {} was kept as it was, this recording is in {}",
                                               error_.message(), options_.out_path, kept));
  } else if (Status s = pending_file_->Commit(ExistingOutput::kReplace); !s.ok()) {
    SetError(s);
  }
  pending_file_.reset();
}

uint64_t Logger::messages_logged() const {
  std::lock_guard<std::mutex> lock(stats_mutex_);
  uint64_t n = 0;
  for (const auto& [name, c] : channels_) n += c.stats.messages;
  return n;
}

double Logger::elapsed_s() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
}

std::vector<std::string> Logger::TakeWarnings() {
  std::lock_guard<std::mutex> lock(stats_mutex_);
  std::vector<std::string> out;
  out.swap(warnings_);
  return out;
}

std::vector<SessionSeen> Logger::Sessions() const {
  std::lock_guard<std::mutex> lock(stats_mutex_);
  return sessions_;
}

ForeignSeen Logger::Foreign() const {
  std::lock_guard<std::mutex> lock(stats_mutex_);
  return foreign_;
}

Status Logger::AnnounceFailure() {
  const Status h = health();
  if (h.ok() || bus_ == nullptr) return Status::Ok();
  samara::logger_status_t m;
  m.utime = NowUtime();
  {
    std::lock_guard<std::mutex> lock(stats_mutex_);
    m.session_id = sessions_.empty() ? 0 : sessions_.front().session_id;
  }
  m.file = options_.out_path;
  m.error = h.message();
  char host[256] = {};
  ::gethostname(host, sizeof host - 1);
  m.hostname = host;
  m.pid = static_cast<int32_t>(::getpid());
  return bus_->Publish(channels::kLoggerStatus, m);
}

std::vector<ChannelStats> Logger::Snapshot() const {
  std::lock_guard<std::mutex> lock(stats_mutex_);
  std::vector<ChannelStats> out;
  for (const auto& [name, c] : channels_) out.push_back(c.stats);
  return out;
}

std::string Logger::StatusLine() {
  std::lock_guard<std::mutex> lock(stats_mutex_);
  std::string line;
  uint64_t total = 0;
  for (auto& [name, c] : channels_) {
    // Rates on the channel's own clock since the previous line.
    const int64_t clock = c.stats.rig_clock ? c.stats.max_message_utime : c.stats.last_utime;
    if (!c.status_clock_set) {
      c.clock_at_status = c.stats.rig_clock ? c.stats.min_message_utime : c.stats.first_utime;
      c.messages_at_status = c.stats.messages > 0 ? 1 : 0;
      c.status_clock_set = true;
    }
    const double dt_s = static_cast<double>(clock - c.clock_at_status) * 1e-6;
    const double rate =
        dt_s > 0 ? static_cast<double>(c.stats.messages - c.messages_at_status) / dt_s : 0.0;
    c.messages_at_status = c.stats.messages;
    c.clock_at_status = clock;
    total += c.stats.messages;
    if (!line.empty()) line += " | ";
    line += fmt::format("{} {} ({:.0f} Hz, {} lost)", name, c.stats.messages, rate,
                        c.stats.sequence_gaps + c.stats.queue_overflows);
  }
  if (line.empty()) line = "no messages yet";
  return fmt::format("samara log: {} messages: {}", total, line);
}

std::string Logger::SummaryTable() const {
  const std::vector<ChannelStats> stats = Snapshot();
  size_t width = 7;
  for (const ChannelStats& s : stats) width = std::max(width, s.channel.size());
  std::string out =
      "rates per second of the rig clock (the messages' own utime); 'receive': a foreign type, "
      "timed by the host on arrival\n";
  out +=
      fmt::format("{:<{}}  {:>10}  {:>10}  {:<7}  {:>12}  {:>8}  {:>8}  {:>9}\n", "channel", width,
                  "messages", "rate [Hz]", "clock", "bytes [B]", "lost", "restarts", "overflows");
  uint64_t messages = 0, bytes = 0, lost = 0, restarts = 0, overflows = 0;
  for (const ChannelStats& s : stats) {
    out += fmt::format("{:<{}}  {:>10}  {:>10.1f}  {:<7}  {:>12}  {:>8}  {:>8}  {:>9}\n", s.channel,
                       width, s.messages, s.mean_rate_hz(), s.rig_clock ? "rig" : "receive",
                       s.bytes, s.sequence_gaps, s.sequence_restarts, s.queue_overflows);
    messages += s.messages;
    bytes += s.bytes;
    lost += s.sequence_gaps;
    restarts += s.sequence_restarts;
    overflows += s.queue_overflows;
  }
  out += fmt::format("{:<{}}  {:>10}  {:>10}  {:<7}  {:>12}  {:>8}  {:>8}  {:>9}\n", "total", width,
                     messages, "", "", bytes, lost, restarts, overflows);
  if (restarts > 0) {
    out += fmt::format(
        "restarts: {} sequence jump{} that no loss explains (a device restarted, or a second "
        "source publishes on the channel); not counted as lost\n",
        restarts, restarts == 1 ? "" : "s");
  }
  const std::vector<SessionSeen> sessions = Sessions();
  const ForeignSeen foreign = Foreign();
  if (!sessions.empty()) out += "rig session: " + DescribeSession(sessions.front()) + "\n";
  if (foreign.other_sessions > 0) {
    out += fmt::format(
        "foreign: {} other session{} published on {}; their messages are in the log beside the "
        "rig's (sample types name no session: replay refuses a log whose sessions interleave):\n",
        foreign.other_sessions, foreign.other_sessions == 1 ? "" : "s", url_);
    for (size_t k = 1; k < sessions.size(); ++k) out += "  " + DescribeSession(sessions[k]) + "\n";
    if (foreign.sessions_not_listed > 0)
      out += fmt::format("  and {} more, not listed\n", foreign.sessions_not_listed);
  }
  if (foreign.markers > 0) {
    out += fmt::format(
        "foreign: {} run marker{} of another session, recorded and flagged; replay and the "
        "dashboard follow only the rig session's markers\n",
        foreign.markers, foreign.markers == 1 ? "" : "s");
  }
  for (const auto& [channel, n] : foreign.commands) {
    out += fmt::format(
        "commands: {} on {}, recorded; the rig acts on none unless external control is on and "
        "the command is authenticated\n",
        n, channel);
  }
  return out;
}

}  // namespace samara::logio
