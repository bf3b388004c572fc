// ATI Net F/T wire protocol, pure (no sockets): RDT requests and records
// over UDP, the TCP READCALINFO command, the status word, and the
// calibration fields of netftapi2.xml. Everything big-endian.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "lib/common/status.h"

namespace samara::drivers::netft {

inline constexpr uint16_t kRdtPort = 49152;
inline constexpr uint16_t kTcpPort = 49151;
inline constexpr uint16_t kHttpPort = 80;
inline constexpr uint16_t kRdtHeader = 0x1234;
inline constexpr size_t kRdtRequestBytes = 8;
inline constexpr size_t kRdtRecordBytes = 36;
inline constexpr size_t kCalInfoRequestBytes = 20;
inline constexpr size_t kCalInfoReplyBytes = 24;

enum class RdtCommand : uint16_t {
  kStop = 0x0000,
  kStartRealtime = 0x0002,   ///< one record per datagram, up to 7000 Hz
  kStartBuffered = 0x0003,   ///< several records per datagram
  kStartMultiUnit = 0x0004,  ///< multi-unit synchronized
  kResetThresholdLatch = 0x0041,
  kSetSoftwareBias = 0x0042,  ///< no reply; applies to every client of the box
};

struct RdtRequest {
  RdtCommand command = RdtCommand::kStop;
  uint32_t sample_count = 0;  ///< 0 = stream forever
};

/// u16 0x1234, u16 command, u32 sample_count — all four bytes of the count.
/// (A widely copied client writes the count with the wrong shifts, which
/// only works for 0: count 1000 must be 00 00 03 E8.)
std::array<uint8_t, kRdtRequestBytes> EncodeRdtRequest(const RdtRequest& request);
/// For emulators: kInvalidArgument for a wrong length or header.
Result<RdtRequest> DecodeRdtRequest(std::span<const uint8_t> bytes);

struct RdtRecord {
  uint32_t rdt_sequence = 0;
  uint32_t ft_sequence = 0;
  uint32_t status = 0;
  std::array<int32_t, 6> counts{};  ///< Fx Fy Fz Tx Ty Tz
};

std::array<uint8_t, kRdtRecordBytes> EncodeRdtRecord(const RdtRecord& record);
/// Appends the records of one datagram (one or, buffered, several). An empty
/// datagram or a length not a multiple of 36 is kInvalidArgument naming the
/// length; nothing is appended then.
Status DecodeRdtRecords(std::span<const uint8_t> datagram, std::vector<RdtRecord>* out);

/// Loss accounting on rdt_sequence. The difference to the newest sequence
/// seen is taken as a signed 32-bit number, so the wrap at 2^32 is a step of
/// one. A forward jump of k counts k−1 lost records. A record older than
/// the newest (reordered) that fills a gap seen within the last 64
/// sequence numbers is delivered and un-counts its loss: a reordered packet
/// is not a drop. A repeat of a sequence already delivered is a duplicate:
/// not delivered, not a drop. A backward jump of more than 64 is taken as a
/// restart of the stream (the box was restarted or another client started
/// it): the tracker resynchronizes without counting anything.
class SequenceTracker {
 public:
  enum class Verdict { kInOrder, kReordered, kDuplicate, kRestart };
  Verdict Observe(uint32_t rdt_sequence);
  void Reset() { *this = SequenceTracker(); }

  uint64_t dropped() const { return dropped_; }
  uint64_t reordered() const { return reordered_; }
  uint64_t duplicates() const { return duplicates_; }
  uint64_t restarts() const { return restarts_; }

 private:
  static constexpr int kWindow = 64;
  bool started_ = false;
  uint32_t newest_ = 0;
  // Bit i set: newest_ − 1 − i has not been seen (it is counted as dropped).
  uint64_t missing_ = 0;
  uint64_t dropped_ = 0;
  uint64_t reordered_ = 0;
  uint64_t duplicates_ = 0;
  uint64_t restarts_ = 0;
};

/// Status word bits (docs/devices.md). 0 is healthy; exactly 0x80010000 is the
/// monitor-condition warning (the threshold monitor tripped: counted, not a
/// fault); any other non-zero word is serious.
struct StatusBit {
  uint32_t mask;
  const char* name;
};
inline constexpr StatusBit kStatusBits[] = {
    {0x80000000u, "error summary"},
    {0x40000000u, "CPU/RAM error"},
    {0x20000000u, "digital board error"},
    {0x10000000u, "analog board error"},
    {0x00100000u, "RDT communication error"},
    {0x00020000u, "saturation or A/D error"},
    {0x00010000u, "monitor condition latched"},
    {0x00004000u, "watchdog"},
    {0x00000200u, "excitation high"},
    {0x00000100u, "excitation low"},
    {0x00000004u, "temperature out of range"},
    {0x00000002u, "HTTP failure"},
};
inline constexpr uint32_t kMonitorConditionWarning = 0x80010000u;

enum class StatusSeverity { kHealthy, kWarning, kSerious };
StatusSeverity ClassifyStatus(uint32_t status);
/// "0x80020000 (error summary, saturation or A/D error)"; unknown bits are
/// named as "bit 0x…".
std::string DescribeStatus(uint32_t status);

/// TCP READCALINFO (command byte 1, 19 zero bytes).
std::array<uint8_t, kCalInfoRequestBytes> EncodeCalInfoRequest();
/// Emulator side: kInvalidArgument unless 20 bytes with command 1.
Status CheckCalInfoRequest(std::span<const uint8_t> bytes);

struct CalInfo {
  uint8_t force_units = 2;   ///< 1 lbf 2 N 3 klbf 4 kN 5 kg 6 g
  uint8_t torque_units = 3;  ///< 1 lbf·in 2 lbf·ft 3 N·m 4 N·mm 5 kg·cm 6 kN·m
  uint32_t counts_per_force = 1000000;
  uint32_t counts_per_torque = 1000000;
  std::array<uint16_t, 6> scale_factors{};
};

std::array<uint8_t, kCalInfoReplyBytes> EncodeCalInfoReply(const CalInfo& info);
/// kDataLoss for a wrong length or header; kOutOfRange for zero counts or
/// unknown unit codes.
Result<CalInfo> DecodeCalInfoReply(std::span<const uint8_t> bytes);

/// Scaling from counts to SI as read from the box (or set in the rig file).
struct Scaling {
  double counts_per_force = 0.0;   ///< counts per force unit of the box
  double counts_per_torque = 0.0;  ///< counts per torque unit of the box
  double newtons_per_force_unit = 1.0;
  double newton_metres_per_torque_unit = 1.0;
  int rdt_rate_hz = 0;  ///< 0 when unknown
  std::string force_unit_name;
  std::string torque_unit_name;
  /// The box's configuration these come from (netftapi2.xml's index; -1
  /// when read another way) and its name (<cfgnam>, when the page has one).
  int configuration = -1;
  std::string configuration_name;

  double ForceN(int32_t counts) const {
    return static_cast<double>(counts) / counts_per_force * newtons_per_force_unit;
  }
  double TorqueNm(int32_t counts) const {
    return static_cast<double>(counts) / counts_per_torque * newton_metres_per_torque_unit;
  }
};

/// Scaling from a READCALINFO reply.
Result<Scaling> ScalingFromCalInfo(const CalInfo& info);

/// Parses cfgcpf, cfgcpt, scfgfu, scfgtu, comrdtrate and cfgnam from
/// netftapi2.xml. Errors name the element ("netftapi2.xml:3:5: <cfgcpf>:
/// …"); a missing cfgcpf/cfgcpt/scfgfu/scfgtu is kInvalidArgument
/// (comrdtrate and cfgnam are optional).
Result<Scaling> ParseNetFtApiXml(std::string_view xml, std::string_view source);

/// The box holds several configurations (calibration, units, tool
/// transform); one is active. The page `/netftapi2.xml?index=N` describes
/// configuration N, and its <setcfgsel> names the active one, whatever N.
/// A plain `/netftapi2.xml` may describe configuration 0, not the active
/// one. ATI's own demo therefore reads index 0, takes setcfgsel, then reads
/// the active configuration's page; so does the driver.
inline constexpr int kMaxConfigurations = 16;
std::string NetFtApiPath(int configuration);
/// <setcfgsel>: kInvalidArgument when absent, not an integer or outside
/// 0..kMaxConfigurations−1.
Result<int> ParseActiveConfiguration(std::string_view xml, std::string_view source);

}  // namespace samara::drivers::netft
