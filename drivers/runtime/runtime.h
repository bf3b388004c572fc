// The driver runtime behind `samara drive`: configures and starts the rig's
// devices, publishes their samples and states on LCM, takes turntable and
// supply commands from LCM (or from the rig's experiment schedule) through
// the guards and the watchdog, and on a stop request, a device fault or the
// end of the schedule leaves every actuator safe.
//
// Commands from the bus: by default none is acted on; each is counted as
// foreign. With external control (rig file [control] external = true and
// the caller's explicit opt-in, RuntimeOptions::external_control) commands
// authenticated with the rig's key (lib/bus/command_auth.h) are applied,
// except while the rig's own schedule runs: the schedule owns the devices
// then, and authenticated commands are counted as not applied.
//
// Sessions: the runtime announces itself on SAMARA_SESSION (session.h)
// and refuses a URL another rig is publishing on.
//
// Clock: a sim rig runs on its simulated clock (time_scale simulated
// seconds per wall second, 0 = as fast as possible); otherwise the host
// clock. Command expiry and the experiment schedule use this clock;
// command staleness is judged on the host clock the sender stamped.
//
// Threads: the control loop (turntable, supply, publishing, LCM handling)
// runs on the caller's thread. Real sensors are read by one thread each;
// sim sensors are polled in the loop, in step with the simulated clock.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "drivers/runtime/backend_registry.h"
#include "drivers/runtime/experiment.h"
#include "drivers/runtime/message_sink.h"
#include "drivers/runtime/rig_file.h"
#include "drivers/runtime/session.h"
#include "lib/bus/command_auth.h"
#include "lib/bus/lcm_bus.h"
#include "lib/common/status.h"
#include "samara/run_marker_t.hpp"

namespace samara::runtime {

// The latest readings, for progress lines and dashboards.
struct LiveReadings {
  int64_t t_us = 0;  // runtime clock
  double rate_rad_per_s = std::numeric_limits<double>::quiet_NaN();  // measured turntable rate
  bool have_wrench = false;
  std::array<double, 3> force_N{};
  std::array<double, 3> torque_Nm{};
  // The power sensor's, else the supply's readings; NaN without either.
  double voltage_V = std::numeric_limits<double>::quiet_NaN();
  double current_A = std::numeric_limits<double>::quiet_NaN();
  double power_W = std::numeric_limits<double>::quiet_NaN();
  // The schedule's phase (run_marker_t::PHASE_*, -1 before it starts).
  int8_t phase = -1;
  int32_t step = -1;
  int32_t planned_steps = 0;
  double phase_elapsed_s = 0.0;
  double phase_planned_s = 0.0;  // a judged SETTLE: its shortest length
  bool stopping = false;          // in the safe stop
};

// Watches a run from the control loop's thread: keep both calls cheap.
class RuntimeObserver {
 public:
  virtual ~RuntimeObserver() = default;
  virtual void OnMarker(const samara::run_marker_t& marker) {}
  virtual void OnTick(const LiveReadings& live) {}
};

struct RuntimeOptions {
  std::optional<double> time_scale;  // overrides [sim] time_scale
  std::optional<double> duration_s;  // stop after this long on the runtime clock
  double control_rate_Hz = 100.0;
  bool run_experiment = true;        // execute [experiment] when present
  // Optional progress lines (phase changes, faults) — e.g. stderr. A write
  // that fails (a closed pipe) is not an error here: the caller decides.
  std::FILE* log = nullptr;
  // Also a line per phase and at start and end (off: faults and warnings only).
  bool log_phases = true;
  // Presence check (session.h): how long to listen before starting, and
  // whether another session on the URL is only warned about (the explicit
  // override) rather than refused.
  double presence_window_s = kPresenceWindowS;
  bool allow_shared_url = false;
  // session_info_t.command: "drive", "run", "hil".
  std::string command = "drive";
  // An ODrive whose settings leave its device watchdog off
  // (odrive::DeviceWatchdogOffReason) is refused at Create unless this is
  // set (--allow-odrive-watchdog-off).
  bool allow_odrive_watchdog_off = false;

  // In-process consumers of every published message (the run's log), and
  // whether messages go on LCM at all (false: in-process only).
  std::vector<MessageSink*> sinks;
  bool publish_on_bus = true;
  // The session announced (id, plan, reproducibility).
  SessionSettings session;
  // Sim rigs: host utime of simulated time 0 (default: the host clock at start).
  std::optional<int64_t> sim_epoch_utime;
  // The URL was claimed for this session already (the campaign runner
  // checks once for all its runs): Run() does not listen again.
  bool url_claimed = false;
  RuntimeObserver* observer = nullptr;
  // Makes the judge of the schedule's SETTLE phases; default: each lasts
  // its settle_s, as a rig file's schedule does.
  std::function<std::unique_ptr<SettleJudge>()> settle_judge;
  // The operator's opt-in to external control (--external-control); the
  // rig file must say so too ([control] external = true), or Create fails.
  bool external_control = false;
};

// OK when the rig file's [control] external and the command line's
// --external-control agree; otherwise one message saying what to add.
Status CheckExternalControl(const RigFile& rig, bool requested);

// What became of the command messages of one channel.
struct CommandCounts {
  uint64_t foreign = 0;      // external control off: counted, nothing changed
  uint64_t accepted = 0;     // authenticated and offered to the devices' watchdog
  uint64_t not_applied = 0;  // authenticated while the schedule owned the devices
  std::array<uint64_t, bus::kCommandRefusalCount> refused{};  // by bus::CommandRefusal
  uint64_t refused_total() const;
};

// Why Run() ended; the campaign runner branches on it.
enum class EndReason {
  kCompleted,      // the [experiment] schedule ran to its end
  kDuration,       // RuntimeOptions::duration_s elapsed
  kStopRequested,  // *stop_requested (a signal: RuntimeSummary::stop_signal)
  kDeviceFault,    // a device fault ended the run (see RuntimeSummary::faults)
};
const char* EndReasonName(EndReason reason);  // "completed", "duration", ...

// FAILED_PRECONDITION naming the device and --allow-odrive-watchdog-off
// when an ODrive turntable's settings leave its device watchdog off and
// `allowed` is false.
Status CheckOdriveWatchdogOptIn(const RigFile& rig, bool allowed);

struct RuntimeSummary {
  double runtime_s = 0.0;        // on the runtime clock
  double wall_s = 0.0;
  uint64_t published = 0;        // messages published
  uint64_t commands_rejected = 0;    // by the watchdog or the limits
  CommandCounts turntable_commands;  // SAMARA_TURNTABLE_CMD
  CommandCounts supply_commands;     // SAMARA_SUPPLY_CMD
  bool experiment_done = false;
  std::vector<std::string> faults;  // "device: message"
  EndReason end_reason = EndReason::kStopRequested;
  int stop_signal = 0;           // with kStopRequested: the signal that asked, 0 if not a signal
  int64_t session_id = 0;        // session_info_t.session_id of this run
  // The schedule's progress when the run ended (all 0/-1 without one).
  int32_t planned_steps = 0;     // setpoints, repeats included
  int32_t steps_complete = 0;    // setpoints whose measure window ran to its end
  int32_t step_reached = -1;     // run_marker_t.step of the phase running at the end
  int8_t phase_reached = 0;      // run_marker_t.PHASE_* of that phase
  int32_t steps_unsettled = 0;   // MEASURE windows that began unsettled
  int64_t start_utime = 0;       // runtime clock's utime at start and at the end
  int64_t end_utime = 0;
  // After the safe stop every actuator was read back safe: the supply's
  // outputs off (asked of the instrument, not the driver's belief), the
  // turntable's measured rate within kSafeRateRadPerS of zero. Otherwise
  // `unconfirmed` says, one sentence per device, what to make safe by hand:
  // "could not confirm 'supply' (gpd3303:///dev/ttyUSB0) is off: no reply
  // to 'STATUS?' within 940 ms. Switch it off by hand."
  bool safe_state_confirmed = false;
  std::vector<std::string> unconfirmed;
  // Run() refused the rig before anything moved because a limit, setpoint
  // or trip is beyond what an instrument can do (bad input, not a fault).
  bool preflight_refused = false;
};

// The turntable counts as stopped below this measured rate (≈ 1 rpm).
inline constexpr double kSafeRateRadPerS = 0.1;

class Runtime {
 public:
  // Builds every device (nothing is configured or moved yet) and, with
  // external control, loads the key file. Errors name the rig-file position.
  static Result<std::unique_ptr<Runtime>> Create(RigFile rig, const BackendRegistry& registry,
                                                 bus::LcmBus* bus, RuntimeOptions options = {});
  ~Runtime();

  // The presence check (session.h) on the bus's URL: FAILED_PRECONDITION
  // when another session or an unannounced publisher of rig channels is
  // there, unless options.allow_shared_url (then a warning on the log).
  // Nothing is configured or moved before it. Run() calls it when the
  // caller has not; a stop request ends the wait early.
  Status ClaimUrl(const std::atomic<bool>* stop_requested = nullptr);

  // Configures and starts every device, then runs the control loop until
  // *stop_requested, the duration, the end of the schedule, or a device
  // fault that ends the run (any fault during a schedule — its data would
  // be useless — and a fault of the turntable or the supply at any time);
  // then switches the supply off, ramps the turntable to zero, publishes
  // the final states and stops every device. summary().end_reason says
  // which; *stop_signal (when given) is copied to summary().stop_signal.
  // A stop requested before the devices start starts nothing. A device
  // that fails to configure or start stops everything before anything
  // moves: the return is then an error naming it; otherwise OK.
  Status Run(const std::atomic<bool>* stop_requested, const std::atomic<int>* stop_signal = nullptr);

  const RuntimeSummary& summary() const { return summary_; }
  const RigFile& rig() const { return rig_; }

 private:
  struct Impl;
  explicit Runtime(RigFile rig);
  RigFile rig_;
  std::unique_ptr<Impl> impl_;
  RuntimeSummary summary_;
  bool url_claimed_ = false;
};

}  // namespace samara::runtime
