// GW Instek GPD-3303S bench supply over its USB virtual COM port.
//
// URI: `gpd3303:///dev/ttyUSB0`, optionally with query options standing for
// settings keys (`gpd3303:///dev/ttyUSB0?baud=115200`). A key given both in
// the URI and in the settings table must agree.
//
// Settings keys ([devices.NAME]; kind, uri, publish_rate_Hz and
// sensor_timeout_s belong to drivers/runtime; any other key is an error):
//   baud                 int     9600      115200, 57600 or 9600, as set on
//                                          the instrument (BAUD0/1/2)
//   status_bit_order     string  "manual"  how STATUS? is decoded:
//                                          "manual" (bit 0 = CH1 CC/CV first,
//                                          the sixth character the output, as
//                                          the programming manual, libsigrok
//                                          and PyGPD3303S read it) or
//                                          "reversed" (bit 7 first; no public
//                                          source, kept for a unit shown to
//                                          need it: configure fails naming
//                                          this key when the decoded baud
//                                          contradicts the port's).
//                                          "firmware" is the old name of
//                                          "reversed".
//   verify_setpoints     bool    true      read every setpoint back (VSET?,
//                                          ISET?, STATUS?) and fail when the
//                                          instrument ignored it
//   reply_timeout_s      float   0.5       wait for a reply beyond the
//                                          instrument's response time
//   status_interval_s    float   2.0       ReadChannel refreshes the output
//                                          state from STATUS? this often (the
//                                          front-panel button can change it)
//   response_time_scale  float   1.0       scales the instrument's minimum
//                                          response times (70/80/400 ms); only
//                                          for emulators: below 1 a real unit
//                                          drops commands
//   deadman_timeout_s    float   0.5       the dead-man supervisor switches
//                                          the outputs off when the driver has
//                                          not beaten for this long (a hung or
//                                          stopped process); a dead process it
//                                          notices at once
//
// Dead-man: the GPD-3303S has no watchdog, so configure starts a supervisor
// process (drivers/io/serial/serial_deadman.h) holding the serial line.
// Start arms it; from then on, if this process dies or hangs, it sends OUT0
// and reads STATUS? back. Stop disarms it once the outputs read back off.
// While it is armed and gone, every setpoint and reading fails (kUnavailable).
//
// Configure only asks (*IDN?, STATUS?, VSET?, ISET?): it sets nothing, so
// `samara doctor` uses it to identify the unit without touching its outputs.
//
// Timing (docs/devices.md): a command is sent only after the previous one's
// minimum response time (set 70 ms, query 80 ms, STATUS? 400 ms) has
// passed; a channel is polled at most at 10 Hz. Before every query stale
// input is flushed, and a query that times out or gets an unparsable reply
// is retried once. Firmware below about 2.00 answers STATUS? in an older
// form followed by two more lines (libsigrok gwinstek-gpd): it is decoded,
// and the two lines are read and set aside.
#pragma once

#include <toml++/toml.h>

#include <array>
#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "drivers/gpd3303/protocol.h"
#include "drivers/interfaces/devices.h"
#include "drivers/io/serial/serial_deadman.h"
#include "drivers/io/serial/serial_port.h"

namespace samara::drivers::gpd3303 {

struct Gpd3303Settings {
  std::string device_path;  // "/dev/ttyUSB0"
  int baud = 9600;
  StatusBitOrder status_bit_order = StatusBitOrder::kManual;
  bool verify_setpoints = true;
  double reply_timeout_s = 0.5;
  double status_interval_s = 2.0;
  double response_time_scale = 1.0;
  double deadman_timeout_s = 0.5;
};

/// Parses the URI and settings table; errors name the key and, for rig
/// files, its file:line:column.
Result<Gpd3303Settings> ParseGpd3303Settings(std::string_view uri, const toml::table& settings);

class Gpd3303Supply final : public BenchSupply {
 public:
  Gpd3303Supply(std::string name, Gpd3303Settings settings);

  /// The *IDN? reply, e.g. "GW INSTEK,GPD-3303S,SN:EM812345,V1.00".
  Result<std::string> Identify() override;
  /// Rounded to 1 mV / 1 mA; kOutOfRange outside 0–32 V / 0–3.2 A and
  /// kInvalidArgument for NaN or a bad channel, before anything is sent.
  /// kFailedPrecondition when the read-back shows the instrument ignored it.
  Status SetVoltage(int channel, double voltage_V) override;
  Status SetCurrentLimit(int channel, double current_A) override;
  /// OUT1 / OUT0 for both channels. Turning on needs the active state.
  Status SetOutput(bool on) override;
  /// VOUT<n>? and IOUT<n>?; set values are the driver's own (read from the
  /// instrument at configure); output state from STATUS?, refreshed every
  /// status_interval_s. Errors: kDeadlineExceeded (no reply after the
  /// retry), kInvalidArgument / kOutOfRange (a reply that does not parse),
  /// kUnavailable (port gone).
  Result<SupplyChannelState> ReadChannel(int channel) override;
  /// Asks the instrument now (STATUS?) whether the outputs are off: true
  /// read back off, false read back on; an error when it does not answer.
  Result<bool> ReadBackOutputsOff() override;
  int channel_count() const override { return model_ != nullptr ? model_->channels : kGpd3303s.channels; }
  DeviceCounters counters() const override { return counters_; }
  /// The model's row (docs/devices.md: 0–32 V, 0–3.2 A a channel) in the tracking
  /// mode STATUS? reported at configure: in parallel CH1 delivers 0–6.4 A,
  /// in series 0–64 V, and CH2 follows CH1. nullopt before configure.
  std::optional<SupplyChannelRange> ChannelRange(int channel) const override;

  const Identity& identity() const { return identity_; }
  /// The last STATUS? decoded.
  const SupplyStatus& status() const { return status_; }
  /// The dead-man supervisor's process (-1 before configure), for tests.
  pid_t deadman_pid() const { return deadman_ != nullptr ? deadman_->pid() : -1; }
  bool deadman_armed() const { return deadman_ != nullptr && deadman_->armed(); }

 protected:
  Status OnConfigure() override;
  Status OnStart() override;
  Status OnStop() override;

 private:
  using Clock = std::chrono::steady_clock;
  enum class Kind { kSet, kQuery, kStatus };

  Status CheckUsable(int channel) const;
  Clock::duration ResponseTime(Kind kind) const;
  void WaitUntilReady();
  Status Send(std::string_view line);  // a set: no reply
  Result<std::string> Query(std::string_view line, Kind kind,
                            const std::function<Status(std::string_view)>& validate);
  Result<double> QueryReading(Reading reading, int channel);
  Result<SupplyStatus> QueryStatus();
  Status SetAndVerify(Reading setpoint, int channel, double value);
  std::string Where() const;
  // The instrument's own error text, for a message about an ignored command.
  std::string InstrumentError();
  Status StartDeadman();
  Status SwitchOffAndCheck();
  // The driver is alive and the line is busy until ready_at_.
  void Beat();
  // kUnavailable once the armed supervisor is gone.
  Status DeadmanHealthy() const;

  Gpd3303Settings settings_;
  const ModelInfo* model_ = nullptr;
  io::SerialPort port_;
  Identity identity_;
  SupplyStatus status_;
  Clock::time_point status_time_{};
  Clock::time_point ready_at_{};
  std::array<Clock::time_point, 3> last_poll_{};
  std::array<double, 3> set_voltage_V_{};
  std::array<double, 3> set_current_A_{};
  DeviceCounters counters_;
  bool confirmed_off_ = false;  // the last stop read the outputs back off
  // Last: destroyed first, while the port is still open.
  std::unique_ptr<io::SerialDeadman> deadman_;
};

/// Factory for the runtime's backend registry: `gpd3303://` URIs.
Result<std::unique_ptr<BenchSupply>> CreateGpd3303Supply(std::string_view uri,
                                                         const toml::table& settings);

}  // namespace samara::drivers::gpd3303
