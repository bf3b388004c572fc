// A GW Instek GPD-3303S on a pseudo-terminal: a thread serves the pty
// master while the driver under test opens path() like /dev/ttyUSB0.
//
// Model: per channel a voltage setpoint, a current limit and a resistive
// load; with the outputs on the channel runs in CV (V = VSET) or, when
// VSET/R exceeds ISET, in CC (I = ISET); off reads 0. The instrument's
// busy times (a quarter of the documented 70 ms after a set, 80 ms to answer a
// query, 400 ms for STATUS?, scaled by time_scale) are modelled: a command
// arriving while the unit is busy is dropped, as the real one drops it.
//
// Variants: reply terminator CR or CR LF, STATUS? bit order, unit suffix on
// readings. Faults (per reply, counted down): garbage, silence, NaN and
// out-of-range readings, partial lines, late replies, and unsolicited stale
// bytes; and an output that ignores OUT0 (counted per OUT0).
#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <deque>
#include <mutex>
#include <random>
#include <string>
#include <thread>

#include "drivers/gpd3303/protocol.h"
#include "drivers/io/serial/pty.h"
#include "lib/common/status.h"

namespace samara::emulators {

struct Gpd3303EmulatorOptions {
  std::string identity = "GW INSTEK,GPD-3303S,SN:EM000001,V1.00";
  drivers::gpd3303::ReplyTerminator terminator = drivers::gpd3303::ReplyTerminator::kCrLf;
  drivers::gpd3303::StatusBitOrder status_bit_order = drivers::gpd3303::StatusBitOrder::kManual;
  // Firmware below about 2.00: STATUS? answers "%1u %1u %1u %1u %1u X %1u X"
  // and two more lines (libsigrok reads and ignores them; their content is
  // not documented, so these are placeholders of the emulator's own).
  bool legacy_status = false;
  bool unit_suffix = true;  // "5.000V" rather than "5.000"
  int baud = 9600;          // reported in STATUS?
  int tracking = 0;         // TRACK at power-up: 0 independent, 1 series, 2 parallel
  double time_scale = 1.0;  // multiplies the instrument's busy times
  std::array<double, 2> load_ohm = {10.0, 10.0};
  uint64_t seed = 1;        // garbage bytes
};

enum class Gpd3303Fault {
  kNone,
  kGarbage,          // the reply is replaced by random bytes
  kSilent,           // commands are read and ignored
  kNanReading,       // readings reply "nanV"
  kOutOfRange,       // readings reply "99.999V"
  kPartialLine,      // the reply lacks its terminator
  kDelayed,          // the reply comes reply_delay late
  kIgnoresOutputOff,  // OUT0 is taken and ignored (a stuck output relay); counts OUT0s
  kRefuseSetpoints,  // VSET/ISET are refused ("Data out of range"); counts setpoints
};

class Gpd3303Emulator {
 public:
  static constexpr int kForever = -1;

  static Result<std::unique_ptr<Gpd3303Emulator>> Start(Gpd3303EmulatorOptions options = {});
  ~Gpd3303Emulator();
  Gpd3303Emulator(const Gpd3303Emulator&) = delete;
  Gpd3303Emulator& operator=(const Gpd3303Emulator&) = delete;

  const std::string& path() const { return path_; }

  /// The next `count` replies (every reply with kForever) suffer `fault`;
  /// kSilent counts commands.
  void InjectFault(Gpd3303Fault fault, int count = kForever,
                   std::chrono::milliseconds reply_delay = std::chrono::milliseconds(0));
  void ClearFaults() { InjectFault(Gpd3303Fault::kNone, 0); }
  /// Writes `bytes` now, unasked, as a reply the host never read would be.
  void SendUnsolicited(const std::string& bytes);
  /// The front-panel OUTPUT key.
  void PressOutputKey();

  double set_voltage_V(int channel) const;
  double set_current_A(int channel) const;
  bool output_on() const;
  int tracking() const;

  uint64_t commands() const { return commands_.load(); }
  /// Commands that arrived while the unit was still busy with the previous.
  uint64_t dropped_commands() const { return dropped_.load(); }
  /// Lines the instrument rejected (unknown, over 15 characters, out of range).
  uint64_t rejected_commands() const { return rejected_.load(); }

 private:
  struct Channel {
    double vset = 0.0;
    double iset = 0.0;
  };

  Gpd3303Emulator(io::PtyPair pty, Gpd3303EmulatorOptions options);
  void Serve(std::stop_token stop);
  // Reply text for a command (empty for none) and how long the unit is busy.
  std::string Handle(const drivers::gpd3303::Command& c, std::chrono::milliseconds* busy);
  double Reading(drivers::gpd3303::Reading reading, int channel) const;  // needs mutex_
  void Reply(const std::string& text, bool is_reading);
  // Reads and drops every command arriving before `end`.
  void BusyUntil(std::chrono::steady_clock::time_point end);

  io::PtyPair pty_;
  std::string path_;
  Gpd3303EmulatorOptions options_;
  mutable std::mutex mutex_;
  std::array<Channel, 2> channels_;
  bool output_ = false;
  int tracking_ = 0;
  bool beep_ = true;
  std::string last_error_ = "No Error.";
  Gpd3303Fault fault_ = Gpd3303Fault::kNone;
  int fault_count_ = 0;
  std::chrono::milliseconds reply_delay_{0};
  std::mt19937_64 rng_;
  std::mutex write_mutex_;
  std::atomic<uint64_t> commands_{0};
  std::atomic<uint64_t> dropped_{0};
  std::atomic<uint64_t> rejected_{0};
  std::deque<std::string> pending_;  // read early, handled after the busy window
  std::jthread thread_;
};

}  // namespace samara::emulators
