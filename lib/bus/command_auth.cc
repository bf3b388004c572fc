#include "lib/bus/command_auth.h"

#include <fcntl.h>
#include <sodium.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>

namespace samara::bus {
namespace {

// sodium_init() is idempotent and thread-safe; it must run before
// randombytes (it picks the entropy source).
void InitSodium() {
  static const int kInit = sodium_init();
  (void)kInit;
}

int HexDigit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

}  // namespace

CommandKey::~CommandKey() { sodium_memzero(bytes_.data(), bytes_.size()); }

Result<CommandKey> CommandKey::FromHex(std::string_view hex) {
  if (hex.size() != 2 * kCommandKeyBytes) {
    return InvalidArgumentError("a command key is 64 hex digits, got " +
                                std::to_string(hex.size()) + " characters");
  }
  CommandKey key;
  for (size_t i = 0; i < kCommandKeyBytes; ++i) {
    const int hi = HexDigit(hex[2 * i]), lo = HexDigit(hex[2 * i + 1]);
    if (hi < 0 || lo < 0)
      return InvalidArgumentError("a command key is 64 hex digits; character " +
                                  std::to_string(2 * i + (hi < 0 ? 1 : 2)) + " is not one");
    key.bytes_[i] = static_cast<uint8_t>(hi * 16 + lo);
  }
  return key;
}

Result<CommandKey> CommandKey::Load(const std::string& path) {
  // O_NOFOLLOW: a symlink is refused, so the mode checked is the file's own.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) {
    const int err = errno;
    if (err == ELOOP)
      return InvalidArgumentError(path + ": key file is a symbolic link; give the file itself");
    return NotFoundError(path + ": cannot open key file: " + std::strerror(err) +
                         " (make one with `samara key new " + path + "`)");
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    return InvalidArgumentError(path + ": key file is not a regular file");
  }
  if ((st.st_mode & (S_IRWXG | S_IRWXO)) != 0) {
    ::close(fd);
    char mode[8];
    std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(st.st_mode & 07777));
    return FailedPreconditionError(path + ": key file has mode " + mode +
                                   "; group and others must have no access to it (chmod 600 " +
                                   path + ")");
  }
  char buf[2 * kCommandKeyBytes + 2];
  size_t got = 0;
  for (;;) {
    const ssize_t n = ::read(fd, buf + got, sizeof buf - got);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int err = errno;
      ::close(fd);
      return DataLossError(path + ": cannot read key file: " + std::strerror(err));
    }
    if (n == 0 || got + static_cast<size_t>(n) == sizeof buf) {
      got += static_cast<size_t>(n);
      break;
    }
    got += static_cast<size_t>(n);
  }
  ::close(fd);
  std::string_view text(buf, got);
  if (!text.empty() && text.back() == '\n') text.remove_suffix(1);
  Result<CommandKey> key = FromHex(text);
  sodium_memzero(buf, sizeof buf);
  if (!key.ok()) {
    return InvalidArgumentError(path + ": malformed key file: " + key.status().message() +
                                " and a newline (make one with `samara key new FILE`)");
  }
  return key;
}

CommandKey CommandKey::Generate() {
  InitSodium();
  CommandKey key;
  randombytes_buf(key.bytes_.data(), key.bytes_.size());
  return key;
}

std::string CommandKey::Hex() const {
  std::string hex(2 * kCommandKeyBytes + 1, '\0');
  sodium_bin2hex(hex.data(), hex.size(), bytes_.data(), bytes_.size());
  hex.pop_back();
  return hex;
}

static_assert(crypto_auth_hmacsha256_BYTES == kCommandMacBytes);
static_assert(crypto_auth_hmacsha256_KEYBYTES == kCommandKeyBytes);

CommandMac ComputeCommandMac(const uint8_t* data, size_t size, const CommandKey& key) {
  CommandMac mac{};
  crypto_auth_hmacsha256(mac.data(), data, size, key.data());
  return mac;
}

bool CommandMacMatches(const CommandMac& mac, const uint8_t* data, size_t size,
                       const CommandKey& key) {
  return crypto_auth_hmacsha256_verify(mac.data(), data, size, key.data()) == 0;
}

const char* CommandRefusalName(CommandRefusal refusal) {
  switch (refusal) {
    case CommandRefusal::kBadMac:
      return "bad MAC";
    case CommandRefusal::kWrongSession:
      return "wrong session";
    case CommandRefusal::kAheadOfClock:
      return "stamped ahead of the host clock";
    case CommandRefusal::kTooOld:
      return "too old";
    case CommandRefusal::kOldSequence:
      return "old sequence";
    case CommandRefusal::kTooManySenders:
      return "too many senders";
  }
  return "unknown";
}

CommandAuthenticator::CommandAuthenticator(CommandKey key, CommandAuthSettings settings)
    : key_(std::move(key)),
      settings_(settings),
      skew_us_(static_cast<int64_t>(settings.max_clock_skew_s * 1e6)),
      timeout_us_(static_cast<int64_t>(settings.command_timeout_s * 1e6)) {
  InitSodium();
  senders_.reserve(settings_.max_senders);
}

uint64_t CommandAuthenticator::refused_total() const {
  uint64_t n = 0;
  for (uint64_t r : refused_) n += r;
  return n;
}

Status CommandAuthenticator::Refuse(CommandRefusal reason) {
  ++refused_[static_cast<size_t>(reason)];
  return FailedPreconditionError(std::string("command refused: ") + CommandRefusalName(reason));
}

Status CommandAuthenticator::CheckFields(const Fields& f, int64_t host_now_utime) {
  if (!CommandMacMatches(f.mac, f.bytes, f.size, key_)) return Refuse(CommandRefusal::kBadMac);
  if (f.session_id != settings_.session_id) return Refuse(CommandRefusal::kWrongSession);
  if (f.utime - host_now_utime > skew_us_) return Refuse(CommandRefusal::kAheadOfClock);
  if (host_now_utime - f.utime > timeout_us_) return Refuse(CommandRefusal::kTooOld);
  auto it = std::find_if(senders_.begin(), senders_.end(),
                         [&](const Sender& s) { return s.id == f.sender_id; });
  if (it != senders_.end()) {
    if (f.sequence <= it->last_sequence) return Refuse(CommandRefusal::kOldSequence);
  } else if (senders_.size() >= settings_.max_senders) {
    // A sender silent for longer than the timeout may give up its place:
    // whatever it had signed before then is too old to be accepted now.
    auto idle =
        std::min_element(senders_.begin(), senders_.end(), [](const Sender& a, const Sender& b) {
          return a.last_accepted_host_utime < b.last_accepted_host_utime;
        });
    if (host_now_utime - idle->last_accepted_host_utime <= timeout_us_) {
      return Refuse(CommandRefusal::kTooManySenders);
    }
    it = idle;
    it->id = f.sender_id;
  } else {
    senders_.push_back({f.sender_id, 0, 0});
    it = senders_.end() - 1;
  }
  it->last_sequence = f.sequence;
  it->last_accepted_host_utime = host_now_utime;
  ++accepted_;
  return Status::Ok();
}

}  // namespace samara::bus
