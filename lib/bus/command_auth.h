// Authenticated commands on the bus: a rig acts on a command message only
// when it carries a valid HMAC-SHA256 (libsodium) keyed with the rig's key
// file, is meant for this rig session, is fresh on the host clock, and is
// newer than anything its sender had accepted before.
//
// The MAC covers the message's LCM encoding (fingerprint included) with
// `mac` all zero and `receive_utime` 0, so a consumer that re-publishes it
// with its receive time does not break it. Any LCM type with the fields
// utime, receive_utime, session_id, sender_id, sequence and byte mac[32]
// can be signed and checked here (turntable_command_t, supply_command_t);
// nothing here knows what a device is.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "lib/common/status.h"

namespace samara::bus {

inline constexpr size_t kCommandKeyBytes = 32;
inline constexpr size_t kCommandMacBytes = 32;
using CommandMac = std::array<uint8_t, kCommandMacBytes>;

// The shared secret of a rig and its external controllers. A key file
// holds it as 64 hex digits and a newline, readable by its owner only.
class CommandKey {
 public:
  // Refused, naming the file: not a regular file (a symlink included),
  // any permission bit for group or others (the fix: chmod 600), or
  // anything but 64 hex digits and an optional newline.
  static Result<CommandKey> Load(const std::string& path);
  static Result<CommandKey> FromHex(std::string_view hex);
  // 32 bytes from libsodium's randombytes.
  static CommandKey Generate();

  CommandKey(const CommandKey& other) = default;
  CommandKey& operator=(const CommandKey& other) = default;
  ~CommandKey();

  std::string Hex() const;  // 64 lowercase hex digits, no newline
  const uint8_t* data() const { return bytes_.data(); }

 private:
  CommandKey() = default;
  std::array<uint8_t, kCommandKeyBytes> bytes_{};
};

// HMAC-SHA256 of bytes; the check is constant-time.
CommandMac ComputeCommandMac(const uint8_t* data, size_t size, const CommandKey& key);
bool CommandMacMatches(const CommandMac& mac, const uint8_t* data, size_t size,
                       const CommandKey& key);

template <typename Msg>
concept AuthenticatedCommand = requires(Msg m) {
  m.utime;
  m.receive_utime;
  m.session_id;
  m.sender_id;
  m.sequence;
  m.mac[kCommandMacBytes - 1];
  m.getEncodedSize();
};

// The bytes the MAC covers.
template <AuthenticatedCommand Msg>
std::vector<uint8_t> BytesToAuthenticate(const Msg& msg) {
  Msg copy = msg;
  for (size_t i = 0; i < kCommandMacBytes; ++i) copy.mac[i] = 0;
  copy.receive_utime = 0;
  std::vector<uint8_t> bytes(static_cast<size_t>(copy.getEncodedSize()));
  copy.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  return bytes;
}

// Sets msg->mac for the message as it is (session_id, sender_id, sequence
// and utime filled in by the caller).
template <AuthenticatedCommand Msg>
void SignCommand(Msg* msg, const CommandKey& key) {
  const std::vector<uint8_t> bytes = BytesToAuthenticate(*msg);
  const CommandMac mac = ComputeCommandMac(bytes.data(), bytes.size(), key);
  for (size_t i = 0; i < kCommandMacBytes; ++i) msg->mac[i] = static_cast<int8_t>(mac[i]);
}

// Why a command was refused, in the order the checks run.
enum class CommandRefusal {
  kBadMac,          // not signed with this rig's key, or altered
  kWrongSession,    // signed for another session (an old one: a replay)
  kAheadOfClock,    // stamped ahead of the host clock by more than the skew
  kTooOld,          // older than command_timeout_s when it arrived
  kOldSequence,     // not newer than its sender's last accepted command (a replay)
  kTooManySenders,  // the sender table is full of senders heard recently
};
inline constexpr size_t kCommandRefusalCount = 6;
const char* CommandRefusalName(CommandRefusal refusal);  // "bad MAC", ...

struct CommandAuthSettings {
  int64_t session_id = 0;          // this rig session (session_info_t.session_id)
  double max_clock_skew_s = 0.1;   // how far ahead of the host clock a sender's stamp may be
  double command_timeout_s = 0.5;  // how old a command may be when it arrives
  size_t max_senders = 16;
};

// Checks commands of one channel. A refused command changes nothing here:
// which later commands are accepted depends on accepted ones only.
// Not thread-safe: one thread (the control loop) calls Check.
class CommandAuthenticator {
 public:
  CommandAuthenticator(CommandKey key, CommandAuthSettings settings);

  // OK when accepted (the sender's sequence then advances); otherwise the
  // refusal, counted under its reason.
  template <AuthenticatedCommand Msg>
  Status Check(const Msg& msg, int64_t host_now_utime) {
    CommandMac mac;
    for (size_t i = 0; i < kCommandMacBytes; ++i) mac[i] = static_cast<uint8_t>(msg.mac[i]);
    const std::vector<uint8_t> bytes = BytesToAuthenticate(msg);
    return CheckFields(
        {bytes.data(), bytes.size(), mac, msg.session_id, msg.sender_id, msg.sequence, msg.utime},
        host_now_utime);
  }

  struct Fields {
    const uint8_t* bytes;  // BytesToAuthenticate()
    size_t size;
    CommandMac mac;
    int64_t session_id, sender_id, sequence, utime;
  };
  Status CheckFields(const Fields& f, int64_t host_now_utime);

  uint64_t accepted() const { return accepted_; }
  uint64_t refused(CommandRefusal reason) const { return refused_[static_cast<size_t>(reason)]; }
  uint64_t refused_total() const;
  size_t senders() const { return senders_.size(); }

 private:
  struct Sender {
    int64_t id = 0;
    int64_t last_sequence = 0;
    int64_t last_accepted_host_utime = 0;
  };
  Status Refuse(CommandRefusal reason);

  CommandKey key_;
  CommandAuthSettings settings_;
  int64_t skew_us_, timeout_us_;
  std::vector<Sender> senders_;
  uint64_t accepted_ = 0;
  std::array<uint64_t, kCommandRefusalCount> refused_{};
};

}  // namespace samara::bus
