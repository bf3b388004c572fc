// ATI Net F/T (and Axia) as a ForceTorqueSensor: RDT streaming over UDP,
// calibration (counts per unit and units) read from the box.
//
// Rig-file URI: netft://HOST[:PORT]   (PORT = the RDT UDP port, default 49152)
//
// Settings (all optional; an unknown key is an error):
//   calinfo_source    "tcp" (default: READCALINFO on tcp_port, which
//                     answers for the active configuration) | "xml" (HTTP
//                     on http_port: /netftapi2.xml?index=0 for <setcfgsel>,
//                     the active configuration, then ?index=<active> for its
//                     cfgcpf, cfgcpt and units, as ATI's demo does) |
//                     "settings" (counts and units must all be given below)
//   counts_per_force  override of the box's counts per force unit
//   counts_per_torque override of the box's counts per torque unit
//   force_units       override, a unit name: "N", "lbf", "kN", "klbf", "kg", "g"
//   torque_units      override: "N-m", "N-mm", "lbf-in", "lbf-ft", "kg-cm", "kN-m"
//   streaming         "realtime" (default, command 0x0002) | "buffered" (0x0003)
//   rdt_rate_hz       the box's RDT output rate; spreads the sample times of
//                     a buffered datagram (default: comrdtrate from the XML)
//   tool_transform    { dx, dy, dz (m), rx, ry, rz (deg) }: report the wrench
//                     in the tool frame (see drivers/ati/common/tool_transform.h)
//   max_force_N       rating: a |force| component above it faults the device
//   max_torque_Nm     rating for torque components
//   tcp_port          READCALINFO port (default 49151)
//   http_port         HTTP port (default 80)
//   timeout_ms        configuration reply timeout (default 1000)
//   receive_buffer_bytes  SO_RCVBUF request (default 1048576)
//   start_attempts    start commands sent before giving up (default 5): a
//                     UDP start can be lost, so it is resent until records
//                     arrive (as the ROS netft driver does)
//   start_timeout_ms  wait for the first record after the first start
//                     (default 100); doubled after every unanswered one
//   local_port        the client's UDP port (default 0: one the kernel
//                     picks at the first configure). It is kept across
//                     reconfigures: boxes in the field do not restream to a
//                     new port without a restart
//
// Faults: a serious status word (anything but 0 and the monitor-condition
// warning 0x80010000) or a reading over the rating faults the device with a
// Status naming the bits or the axis; the warning is counted. Drops are
// counted from rdt_sequence gaps (see SequenceTracker), malformed datagrams
// are counted and skipped. Counts are never flipped or re-signed.
#pragma once

#include <toml++/toml.h>

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "drivers/ati/common/tool_transform.h"
#include "drivers/ati/netft/protocol.h"
#include "drivers/interfaces/devices.h"
#include "drivers/io/net/udp_socket.h"
#include "lib/common/status.h"

namespace samara::drivers::netft {

enum class CalInfoSource { kTcp, kXml, kSettings };
enum class Streaming { kRealtime, kBuffered };

struct NetFtConfig {
  std::string host;
  uint16_t rdt_port = kRdtPort;
  uint16_t tcp_port = kTcpPort;
  uint16_t http_port = kHttpPort;
  CalInfoSource calinfo_source = CalInfoSource::kTcp;
  Streaming streaming = Streaming::kRealtime;
  std::optional<double> counts_per_force;
  std::optional<double> counts_per_torque;
  std::optional<std::string> force_units;
  std::optional<std::string> torque_units;
  std::optional<int> rdt_rate_hz;
  std::optional<ati::ToolTransform> tool_transform;
  std::optional<double> max_force_N;
  std::optional<double> max_torque_Nm;
  std::chrono::microseconds timeout{std::chrono::milliseconds(1000)};
  int receive_buffer_bytes = 1 << 20;
  int start_attempts = 5;
  std::chrono::microseconds start_timeout{std::chrono::milliseconds(100)};
  uint16_t local_port = 0;
};

/// Parses the URI and settings described above.
Result<NetFtConfig> ParseNetFtConfig(std::string_view uri, const toml::table& settings);

/// The active configuration as netftapi2.xml tells it (index and scaling),
/// read as the driver does with calinfo_source = "xml". For `samara doctor`.
Result<Scaling> ReadActiveConfiguration(const std::string& host, uint16_t http_port,
                                        std::chrono::microseconds timeout);

/// Counters beyond DeviceCounters.
struct NetFtCounters {
  uint64_t datagrams = 0;
  uint64_t reordered = 0;   ///< late records that filled a gap (delivered)
  uint64_t duplicates = 0;  ///< repeats (not delivered)
  uint64_t restarts = 0;    ///< stream restarts seen in rdt_sequence
  uint64_t monitor_warnings = 0;
  uint64_t serious_status = 0;
  /// Start commands the last start took until records arrived (1 when the
  /// first was answered), and those resent over the sensor's life.
  int last_start_attempts = 0;
  uint64_t start_resends = 0;
};

class NetFtSensor : public ForceTorqueSensor {
 public:
  NetFtSensor(std::string name, NetFtConfig config);
  ~NetFtSensor() override;

  /// Appends the samples of every datagram that arrived within `timeout`
  /// (at least one), draining the socket. On a serious status word or an
  /// over-rating reading it still appends what it received, then faults the
  /// device and returns the error.
  Status Read(std::chrono::microseconds timeout, std::vector<ForceTorqueSample>* out) override;
  /// Sends the software-bias command (0x0042): the box zeroes its output.
  Status Bias() override;
  DeviceCounters counters() const override;
  NetFtCounters netft_counters() const;
  /// The rating in the configuration (max_force_N, max_torque_Nm), when set.
  std::optional<std::array<double, 6>> RatedRange() const override {
    if (!config_.max_force_N || !config_.max_torque_Nm) return std::nullopt;
    const double f = *config_.max_force_N, t = *config_.max_torque_Nm;
    return std::array<double, 6>{f, f, f, t, t, t};
  }

  /// The scaling in use after Configure().
  const Scaling& scaling() const { return scaling_; }
  const NetFtConfig& config() const { return config_; }
  /// The client's UDP port (after the first configure).
  uint16_t local_port() const { return socket_.local_port(); }

 protected:
  Status OnConfigure() override;
  Status OnStart() override;
  Status OnStop() override;

 private:
  Status SendCommand(RdtCommand command, uint32_t sample_count = 0);
  Result<Scaling> ReadScaling();
  Result<std::string> HttpPage(const std::string& path);
  // Converts one datagram's records; returns a fault Status if one is due.
  Status ProcessDatagram(std::span<const uint8_t> datagram, int64_t receive_utime,
                         std::vector<ForceTorqueSample>* out);

  NetFtConfig config_;
  io::UdpSocket socket_;
  Scaling scaling_;
  ati::Matrix6d tool_ = ati::Matrix6d::Identity();
  bool has_tool_ = false;
  SequenceTracker tracker_;
  DeviceCounters counters_;
  NetFtCounters extra_;
  std::vector<RdtRecord> records_;  // reused per datagram
  std::vector<uint8_t> buffer_;
  Status pending_error_;  // a socket error seen after samples were delivered
  // The datagram that answered the start command, delivered by the next Read.
  std::optional<std::vector<uint8_t>> first_datagram_;
  int64_t first_receive_utime_ = 0;
};

/// The rig-file factory: `netft://HOST[:PORT]` with the settings above.
Result<std::unique_ptr<ForceTorqueSensor>> CreateNetFtSensor(std::string_view uri,
                                                             const toml::table& settings);

}  // namespace samara::drivers::netft
