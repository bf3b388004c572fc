// The virtual bench: one object holding the simulated clock and the truth
// state (turntable, supply, motors, load-cell bias) that every sim backend
// shares, so a command to the sim turntable shows up in the sim load cell.
//
// Deterministic under SimParams::seed: each sample stream draws its noise
// from its own generator seeded from (seed, stream name), and samples are
// produced at fixed times on the simulated clock, so the same commands at
// the same simulated times give bit-identical samples.
//
// Threading: not thread-safe; the runtime drives a sim rig from one thread.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "drivers/sim/sim_params.h"
#include "lib/common/status.h"
#include "lib/models/propeller.h"
#include "lib/models/revolving_wing.h"

namespace samara::sim {

// A periodic sample source on the simulated clock (a sim sensor).
class SimStream {
 public:
  virtual ~SimStream() = default;
  // Produces the sample due at simulated time t_us (µs since the rig start).
  virtual void Emit(int64_t t_us) = 0;

 private:
  friend class SimRig;
  double rate_Hz_ = 1.0;
  int64_t start_us_ = 0;
  int64_t index_ = 0;
  int64_t due_us_ = 0;
};

struct SimTurntableTruth {
  double angle_rad = 0.0;
  double rate_rad_per_s = 0.0;
  double commanded_rate_rad_per_s = 0.0;
};

struct SimSupplyChannel {
  double set_voltage_V = 0.0;
  double set_current_A = 0.0;
};

class SimRig {
 public:
  // epoch_utime: host time that simulated time 0 maps to.
  static Result<std::unique_ptr<SimRig>> Create(const SimParams& params, int64_t epoch_utime);

  const SimParams& params() const { return params_; }

  // Simulated clock, µs since the start; AdvanceTo never goes back.
  int64_t now_us() const { return now_us_; }
  double now_s() const { return now_us_ * 1e-6; }
  int64_t epoch_utime() const { return epoch_utime_; }
  int64_t ToUtime(int64_t t_us) const { return epoch_utime_ + t_us; }
  int64_t NowUtime() const { return epoch_utime_ + now_us_; }
  // Integrates the physics and emits every stream sample due up to t_us.
  void AdvanceTo(int64_t t_us);

  // Streams are emitted in registration order at equal times.
  void AddStream(SimStream* stream, double rate_Hz);
  void RemoveStream(SimStream* stream);

  // Turntable.
  void CommandTurntable(double rate_rad_per_s) {
    turntable_.commanded_rate_rad_per_s = rate_rad_per_s;
    ramp_rad_per_s2_ = 0.0;
  }
  // The servo's own ramp: the setpoint moves to `rate_rad_per_s` at
  // `rad_per_s2` on the simulated clock, with nobody commanding it.
  void RampTurntableTo(double rate_rad_per_s, double rad_per_s2) {
    ramp_target_rad_per_s_ = rate_rad_per_s;
    ramp_rad_per_s2_ = rad_per_s2;
  }
  // Injected fault: the platform jams and its speed decays to zero
  // whatever is commanded.
  void StallTurntable() { turntable_stalled_ = true; }
  const SimTurntableTruth& turntable() const { return turntable_; }

  // Supply (channels 1..2); outputs switch together, as on the GPD-3303.
  static constexpr int kSupplyChannels = 2;
  void SetSupplyVoltage(int channel, double volts) { supply_[channel - 1].set_voltage_V = volts; }
  void SetSupplyCurrentLimit(int channel, double amps) { supply_[channel - 1].set_current_A = amps; }
  void SetSupplyOutput(bool on) { output_on_ = on; }
  const SimSupplyChannel& supply(int channel) const { return supply_[channel - 1]; }
  bool output_on() const { return output_on_; }
  // What the channel delivers now (constant-current mode under the limit).
  double OutputVoltage(int channel) const;
  double OutputCurrent(int channel) const;

  // Motors: speed of each (they are identical), current of one.
  double motor_omega_rad_per_s() const { return motor_omega_rad_per_s_; }
  double propeller_thrust_N() const { return prop_thrust_N_; }

  // Wing pair coefficients (0 without a wing payload).
  double C_T() const { return wing_.C_T; }
  double C_Q() const { return wing_.C_Q; }

  // The load-cell reading without noise: load + bias(t) − software bias.
  std::array<double, 6> CellReading() const;
  // The load alone, in the cell frame (Fx Fy Fz Tx Ty Tz).
  std::array<double, 6> CellLoad() const;
  // Software bias: the current noise-free reading becomes zero.
  void BiasCell() { software_bias_ = RawCell(); }

  // A generator for a stream, seeded from the rig seed and `stream_name`.
  std::mt19937_64 MakeGenerator(const std::string& stream_name) const;

 private:
  explicit SimRig(const SimParams& params, int64_t epoch_utime);
  Status Init();
  void Integrate(int64_t to_us);
  void UpdateMotorTarget();
  std::array<double, 6> RawCell() const;

  SimParams params_;
  int64_t epoch_utime_;
  int64_t now_us_ = 0;
  int64_t last_motor_update_us_ = -1;
  SimTurntableTruth turntable_;
  double ramp_target_rad_per_s_ = 0.0;
  double ramp_rad_per_s2_ = 0.0;
  bool turntable_stalled_ = false;
  std::array<SimSupplyChannel, kSupplyChannels> supply_{};
  bool output_on_ = false;
  double motor_omega_rad_per_s_ = 0.0;
  double motor_omega_target_rad_per_s_ = 0.0;
  double prop_thrust_N_ = 0.0;
  models::WingCoefficients<double> wing_{};
  models::MotorConstants motor_{};
  models::PropellerCoefficients<double> prop_{};
  models::PropellerSpec prop_spec_{};
  std::array<double, 6> bias0_{};
  std::array<double, 6> drift_per_s_{};
  std::array<double, 6> software_bias_{};
  std::vector<SimStream*> streams_;
};

}  // namespace samara::sim
