// An ATI Net F/T on 127.0.0.1 for tests: the RDT UDP server (start, stop,
// bias; real-time and buffered), the TCP READCALINFO server and the HTTP
// netftapi2.xml page, each on an ephemeral port. It streams a known wrench
// and injects faults chosen by rdt_sequence, so tests are deterministic
// however the threads are scheduled.
#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "drivers/ati/netft/protocol.h"
#include "drivers/io/net/tcp.h"
#include "drivers/io/net/udp_socket.h"
#include "lib/common/status.h"

namespace samara::emulators {

struct NetFtFaults {
  std::set<uint32_t> drop;        ///< records never sent
  std::set<uint32_t> swap_next;   ///< record s is sent after s+1
  std::set<uint32_t> duplicate;   ///< record sent twice
  std::set<uint32_t> garbage_after;  ///< a wrong-size datagram follows record s
  size_t garbage_bytes = 35;
  /// From this sequence on, records carry `status` (0 = never).
  uint32_t status_from = 0;
  uint32_t status = 0;
  /// No record after this sequence is sent (the box stops answering).
  std::optional<uint32_t> silent_after;
  /// From this sequence on, counts are `override_counts` (e.g. over range).
  std::optional<uint32_t> override_from;
  std::array<int32_t, 6> override_counts{};
  /// Answer TCP READCALINFO with this many bytes only (0 = full reply).
  size_t truncate_calinfo = 0;
  /// Serve this instead of the generated netftapi2.xml.
  std::optional<std::string> xml_override;
  bool http_404 = false;
  /// The next this many start commands are lost on the way (a UDP start
  /// can be: the driver must resend it).
  int lose_start_commands = 0;
  /// As a box in the field: once streaming to a client, it never streams to
  /// another port (a reconfigured client on a new port gets nothing).
  bool sticky_client = false;
};

struct NetFtEmulatorOptions {
  drivers::netft::CalInfo calinfo;  ///< units, counts per force / torque
  /// The box's configurations, as netftapi2.xml?index=N serves them; when
  /// given, `calinfo` becomes configurations[active_configuration] (what
  /// READCALINFO answers and the stream is scaled with).
  std::vector<drivers::netft::CalInfo> configurations;
  int active_configuration = 0;
  int rate_hz = 2000;               ///< RDT record rate
  int records_per_datagram = 4;     ///< in buffered mode
  uint32_t first_sequence = 1;
  /// The applied wrench in the box's units (force units, torque units).
  std::array<double, 6> wrench{1.0, -2.0, 3.0, 0.1, -0.2, 0.3};
  NetFtFaults faults;
  /// The box's web server switched off: nothing listens on http_port().
  bool http_off = false;
};

class NetFtEmulator {
 public:
  static Result<std::unique_ptr<NetFtEmulator>> Start(NetFtEmulatorOptions options);
  ~NetFtEmulator();

  uint16_t rdt_port() const { return udp_.local_port(); }
  uint16_t tcp_port() const { return tcp_.local_port(); }
  uint16_t http_port() const { return http_port_; }
  std::string rdt_uri() const;

  void SetWrench(const std::array<double, 6>& wrench);
  void SetFaults(const NetFtFaults& faults);
  /// Counts that the current wrench produces (before the box's bias).
  std::array<int32_t, 6> CountsFor(const std::array<double, 6>& wrench) const;
  /// The netftapi2.xml the HTTP server returns for configuration `index`
  /// (a plain /netftapi2.xml is configuration 0's page).
  std::string Xml(int index = 0) const;
  /// Start commands lost so far (lose_start_commands).
  int lost_start_commands() const { return lost_starts_.load(); }

  /// Blocks until `count` commands of this kind have arrived in total.
  bool WaitForCommands(drivers::netft::RdtCommand command, int count,
                       std::chrono::milliseconds timeout);
  int command_count(drivers::netft::RdtCommand command) const;
  uint32_t last_sample_count() const;
  uint64_t records_sent() const { return records_sent_.load(); }
  int malformed_requests() const { return malformed_requests_.load(); }

 private:
  explicit NetFtEmulator(NetFtEmulatorOptions options) : options_(std::move(options)) {}
  void UdpLoop();
  void TcpLoop();
  void HttpLoop();
  void HandleRequest(std::span<const uint8_t> bytes, const io::Endpoint& from);
  void SendDue();

  NetFtEmulatorOptions options_;  // guarded by mu_
  io::UdpSocket udp_;
  io::TcpListener tcp_;
  io::TcpListener http_;
  uint16_t http_port_ = 0;
  std::atomic<bool> quit_{false};
  std::thread udp_thread_, tcp_thread_, http_thread_;

  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::array<int, 0x100> commands_{};
  uint32_t last_sample_count_ = 0;
  bool streaming_ = false;
  bool buffered_ = false;
  io::Endpoint client_;
  uint32_t remaining_ = 0;  // records left for a sample_count request, 0 = forever
  uint32_t next_sequence_ = 1;
  uint32_t ft_sequence_ = 0;
  std::array<int32_t, 6> bias_counts_{};
  std::chrono::steady_clock::time_point next_send_;
  std::optional<std::array<uint8_t, drivers::netft::kRdtRecordBytes>> held_;  // for swaps
  std::atomic<uint64_t> records_sent_{0};
  std::atomic<int> malformed_requests_{0};
  std::atomic<int> lost_starts_{0};
  bool have_sticky_client_ = false;
};

}  // namespace samara::emulators
