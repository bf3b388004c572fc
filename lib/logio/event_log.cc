#include "lib/logio/event_log.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cstring>
#include <filesystem>

#include "lib/logio/big_endian.h"

namespace samara::logio {
namespace {

// A corrupt length must not make the reader buffer gigabytes; LCM itself
// refuses messages this large on every transport.
constexpr uint64_t kMaxEventDataBytes = 256ull << 20;
constexpr size_t kReadChunk = 1 << 20;
constexpr size_t kMaxWarnings = 50;
constexpr size_t kPrefetchAhead = 2048;
constexpr uint8_t kSyncBytes[4] = {0xED, 0xA1, 0xDA, 0x01};


}  // namespace

EventLogReader::EventLogReader(std::FILE* file, bool owned, std::string name)
    : file_(file), owned_(owned), name_(std::move(name)) {}

EventLogReader::~EventLogReader() {
  if (map_ != nullptr) ::munmap(map_, map_size_);
  if (owned_ && file_ != nullptr) std::fclose(file_);
}

Result<std::unique_ptr<EventLogReader>> EventLogReader::Open(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    return InvalidArgumentError(path + ": is a directory, not an LCM event log");
  }
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) return NotFoundError(fmt::format("{}: cannot open: {}", path, std::strerror(errno)));
  std::unique_ptr<EventLogReader> reader(new EventLogReader(f, true, path));
  // Replay reads whole logs at page-cache speed: map a regular file instead
  // of copying it through read(2). Anything else (a pipe) is streamed.
  struct stat st {};
  if (::fstat(::fileno(f), &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0) {
    void* m = ::mmap(nullptr, static_cast<size_t>(st.st_size), PROT_READ,
                     MAP_PRIVATE | MAP_POPULATE, ::fileno(f), 0);
    if (m != MAP_FAILED) {
      reader->map_ = m;
      reader->map_size_ = static_cast<size_t>(st.st_size);
      reader->data_ = static_cast<const uint8_t*>(m);
      reader->end_ = reader->map_size_;
      reader->eof_ = true;
    }
  }
  return reader;
}

std::unique_ptr<EventLogReader> EventLogReader::FromStream(std::FILE* file, std::string name) {
  return std::unique_ptr<EventLogReader>(new EventLogReader(file, false, std::move(name)));
}

Status EventLogReader::Fill(size_t n) {
  while (Available() < n && !eof_) {
    // Compact only when more bytes are needed: the unread tail is less than
    // one event, so this moves a few bytes per chunk read.
    if (pos_ > 0) {
      std::memmove(buffer_.get(), data_ + pos_, Available());
      end_ -= pos_;
      consumed_ += pos_;
      pos_ = 0;
    }
    if (capacity_ < std::max(n, kReadChunk)) {
      size_t grown = std::max({n, kReadChunk, capacity_ * 2});
      std::unique_ptr<uint8_t[]> bigger(new uint8_t[grown]);
      if (end_ > 0) std::memcpy(bigger.get(), buffer_.get(), end_);
      buffer_ = std::move(bigger);
      capacity_ = grown;
    }
    data_ = buffer_.get();
    const size_t want = capacity_ - end_;
    const size_t got = std::fread(buffer_.get() + end_, 1, want, file_);
    end_ += got;
    if (got < want) {
      if (std::ferror(file_)) {
        return DataLossError(fmt::format("{}: read error at byte {}: {}", name_, consumed_ + end_,
                                         std::strerror(errno)));
      }
      eof_ = true;
    }
  }
  return Status::Ok();
}

void EventLogReader::Skip(size_t n, const char* why) {
  if (!in_garbage_) {
    ++stats_.corrupt_events;
    if (stats_.warnings.size() < kMaxWarnings) {
      stats_.warnings.push_back(fmt::format("{}: byte {}: {}; resynchronizing", name_, Offset(), why));
    }
    in_garbage_ = true;
  }
  stats_.skipped_bytes += n;
  pos_ += n;
}

Status EventLogReader::ScanToSync() {
  for (;;) {
    SAMARA_RETURN_IF_ERROR(Fill(4));
    if (Available() < 4) {
      if (Available() > 0) Skip(Available(), "garbage at the end");
      return Status::Ok();
    }
    const uint8_t* begin = data_ + pos_;
    const uint8_t* end = data_ + end_;
    const uint8_t* hit = std::search(begin, end, kSyncBytes, kSyncBytes + 4);
    if (hit != end) {
      if (hit != begin) Skip(static_cast<size_t>(hit - begin), "no sync word");
      return Status::Ok();
    }
    // Keep the last 3 bytes: they may start a sync word split across reads.
    Skip(Available() - 3, "no sync word");
    if (eof_) {
      Skip(Available(), "garbage at the end");
      return Status::Ok();
    }
    SAMARA_RETURN_IF_ERROR(Fill(Available() + kReadChunk));
  }
}

Result<bool> EventLogReader::Next(LogEvent* event) {
  LogEventView view;
  Result<bool> more = Next(&view);
  if (!more.ok() || !*more) return more;
  event->event_number = view.event_number;
  event->timestamp_us = view.timestamp_us;
  event->channel.assign(view.channel);
  event->data.assign(view.data, view.data + view.size);
  return true;
}

Result<bool> EventLogReader::Next(LogEventView* event) {
  for (;;) {
    if (Available() < kEventHeaderBytes) SAMARA_RETURN_IF_ERROR(Fill(kEventHeaderBytes));
    if (Available() == 0) return false;
    const uint8_t* h = data_ + pos_;
    if (Available() < 4 || LoadBigU32(h) != kEventSync) {
      if (Available() >= 4 || !std::equal(h, h + Available(), kSyncBytes)) {
        SAMARA_RETURN_IF_ERROR(ScanToSync());
        continue;
      }
    }
    if (Available() < kEventHeaderBytes) {
      stats_.truncated_tail = true;
      stats_.warnings.push_back(fmt::format(
          "{}: byte {}: last event cut short (header incomplete), skipped", name_, Offset()));
      stats_.skipped_bytes += Available();
      pos_ = end_;
      return false;
    }
    const uint32_t channel_len = LoadBigU32(h + 20);
    const uint32_t data_len = LoadBigU32(h + 24);
    if (channel_len == 0 || channel_len >= kMaxChannelLength) {
      Skip(1, "bad channel length");
      continue;
    }
    if (data_len > kMaxEventDataBytes) {
      Skip(1, "implausible data length");
      continue;
    }
    const size_t total = kEventHeaderBytes + channel_len + data_len;
    if (Available() < total) {
      SAMARA_RETURN_IF_ERROR(Fill(total));
      h = data_ + pos_;  // Fill may have moved the buffer
    }
    if (Available() < total) {
      // Cut short: the tail of a crashed write, unless another event follows
      // (then this header is corrupt and the reader resumes there).
      const uint8_t* end = data_ + end_;
      if (std::search(h + 1, end, kSyncBytes, kSyncBytes + 4) != end) {
        Skip(1, "event overruns the next one");
        continue;
      }
      stats_.truncated_tail = true;
      stats_.warnings.push_back(fmt::format(
          "{}: byte {}: last event cut short ({} of {} bytes), skipped", name_, Offset(),
          Available(), total));
      stats_.skipped_bytes += Available();
      pos_ = end_;
      return false;
    }
    event->event_number = LoadBigI64(h + 4);
    event->timestamp_us = LoadBigI64(h + 12);
    event->channel =
        std::string_view(reinterpret_cast<const char*>(h + kEventHeaderBytes), channel_len);
    event->data = h + kEventHeaderBytes + channel_len;
    event->size = data_len;
    event->offset = Offset();
    pos_ += total;
    // The hardware prefetcher stops at 4 KiB page edges of a mapped file;
    // ask for the bytes a few events ahead so they arrive before they are read.
    if (pos_ + kPrefetchAhead < end_) __builtin_prefetch(data_ + pos_ + kPrefetchAhead);
    in_garbage_ = false;
    ++stats_.events;
    return true;
  }
}

bool LooksLikeEventLog(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) return false;
  uint8_t b[4];
  bool ok = std::fread(b, 1, 4, f) == 4 && LoadBigU32(b) == kEventSync;
  std::fclose(f);
  return ok;
}

EventLogWriter::EventLogWriter(std::FILE* file, std::string path)
    : file_(file), path_(std::move(path)), stdio_buffer_(1 << 20) {
  std::setvbuf(file_, stdio_buffer_.data(), _IOFBF, stdio_buffer_.size());
}

EventLogWriter::~EventLogWriter() { (void)Close(); }

Result<std::unique_ptr<EventLogWriter>> EventLogWriter::Create(const std::string& path,
                                                               bool overwrite) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    return InvalidArgumentError(path + ": is a directory");
  }
  // Always a new file, never through a symbolic link: a link planted at
  // the path (or at a temporary name beside it) is refused, not followed.
  // Replacing removes the old name first, so the new file is still made
  // with O_EXCL.
  auto is_link = [&] {
    struct stat info{};
    return ::lstat(path.c_str(), &info) == 0 && S_ISLNK(info.st_mode);
  };
  auto link_refused = [&] {
    return InvalidArgumentError(
        path + ": is a symbolic link; a log is never written through one (remove it, or name "
               "the file it points to)");
  };
  if (is_link()) return link_refused();
  if (struct stat info{}; overwrite && ::lstat(path.c_str(), &info) == 0) {
    if (!S_ISREG(info.st_mode)) {
      return InvalidArgumentError(path + ": exists and is not a regular file; not replaced");
    }
    if (::unlink(path.c_str()) != 0 && errno != ENOENT) {
      return InvalidArgumentError(
          fmt::format("{}: cannot replace: {}", path, std::strerror(errno)));
    }
  }
  const int flags = O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC;
  int fd = ::open(path.c_str(), flags, 0644);
  if (fd < 0) {
    int err = errno;
    if (err == EEXIST || err == ELOOP) {
      if (is_link()) return link_refused();
      return FailedPreconditionError(path + ": exists; pass --force to replace it");
    }
    if (err == ENOENT) return NotFoundError(path + ": directory does not exist");
    return InvalidArgumentError(fmt::format("{}: cannot create: {}", path, std::strerror(err)));
  }
  return FromFd(fd, path);
}

Result<std::unique_ptr<EventLogWriter>> EventLogWriter::FromFd(int fd, std::string path) {
  std::FILE* f = ::fdopen(fd, "wb");
  if (f == nullptr) {
    ::close(fd);
    return InternalError(path + ": fdopen failed");
  }
  return std::unique_ptr<EventLogWriter>(new EventLogWriter(f, std::move(path)));
}

Status EventLogWriter::Write(std::string_view channel, int64_t timestamp_us, const void* data,
                             size_t size) {
  if (!error_.ok()) return error_;
  if (file_ == nullptr) return FailedPreconditionError(path_ + ": writer is closed");
  if (channel.empty() || channel.size() >= kMaxChannelLength) {
    return InvalidArgumentError(fmt::format("channel name of {} bytes cannot be logged", channel.size()));
  }
  if (size > kMaxEventDataBytes) return OutOfRangeError("event data too large to log");
  uint8_t header[kEventHeaderBytes];
  StoreBigU32(header, kEventSync);
  StoreBigI64(header + 4, next_event_number_);
  StoreBigI64(header + 12, timestamp_us);
  StoreBigU32(header + 20, static_cast<uint32_t>(channel.size()));
  StoreBigU32(header + 24, static_cast<uint32_t>(size));
  if (std::fwrite(header, 1, sizeof header, file_) != sizeof header ||
      std::fwrite(channel.data(), 1, channel.size(), file_) != channel.size() ||
      (size > 0 && std::fwrite(data, 1, size, file_) != size)) {
    error_ = DataLossError(fmt::format("{}: write failed: {}", path_, std::strerror(errno)));
    return error_;
  }
  ++next_event_number_;
  bytes_written_ += sizeof header + channel.size() + size;
  return Status::Ok();
}

Status EventLogWriter::Flush() {
  if (!error_.ok()) return error_;
  if (file_ == nullptr) return Status::Ok();
  if (std::fflush(file_) != 0 || ::fdatasync(::fileno(file_)) != 0) {
    // EINVAL: fdatasync is not supported on this file (a pipe); the data is
    // still handed to the kernel.
    if (errno != EINVAL && errno != EROFS) {
      error_ = DataLossError(fmt::format("{}: write failed: {}", path_, std::strerror(errno)));
      return error_;
    }
  }
  return Status::Ok();
}

Status EventLogWriter::Close() {
  if (file_ == nullptr) return error_;
  Status s = Flush();
  if (std::fclose(file_) != 0 && s.ok()) {
    s = DataLossError(fmt::format("{}: close failed: {}", path_, std::strerror(errno)));
  }
  file_ = nullptr;
  if (!s.ok()) error_ = s;
  return s;
}

}  // namespace samara::logio
