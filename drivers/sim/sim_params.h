// Truth parameters of the simulated bench, read from a rig file's [sim]
// table. Defaults are the paper-like values of docs/models.md §10.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <toml++/toml.h>

#include "lib/common/status.h"

namespace samara::sim {

// What sits on the turntable, which decides what the load cell sees.
enum class Payload {
  kWing,  // a revolving wing pair: thrust read as a moment about the arm, drag torque on Tz
  kProp,  // two motor-driven propellers at r_m: Tz = 2 r_m t_p − k_d Ω²
  kHil,   // the robot: wings and propellers together (hardware in the loop)
};
const char* PayloadName(Payload payload);

// Which cell axis carries the thrust moment (wing test): Tx or Ty.
enum class CellAxis { kTx = 3, kTy = 4 };

struct SimParams {
  Payload payload = Payload::kWing;
  uint64_t seed = 1;
  // Simulated seconds per wall second; 0 runs as fast as the host can.
  double time_scale = 1.0;

  // Wing pair (payload wing or hil): a chord table root→tip and the pitch.
  std::string wing_name = "w";
  std::vector<double> wing_r_m;
  std::vector<double> wing_chord_m;
  double beta_rad = 0.0;
  double C_L0 = 0.10, C_L1 = 1.70, C_D0 = 0.0437, C_D1 = 1.106;
  double rho_kg_per_m3 = 1.204;

  // Motor and propeller (payload prop or hil).
  double k_m_V_s_per_rad = 6.58e-4;
  double R_m_ohm = 0.87;
  double c1 = 6.23e-8, c2 = 0.535, c3 = 2.32e-10, kappa_p = 1.2;
  double r_p_m = 0.02;
  double r_m_m = 0.247;       // propeller radius on the platform
  double k_d_N_m_s2 = 1.0e-5; // platform drag torque coefficient
  int motor_count = 2;        // motors in parallel on the supply channel
  int motor_channel = 1;      // supply channel that drives them
  double motor_time_constant_s = 0.05;

  // Turntable speed loop.
  double turntable_time_constant_s = 0.3;
  double turntable_rate_noise_rad_per_s = 0.002;

  // Load cell: geometry, noise (per sample, at the configured rate), bias.
  double arm_m = 0.150;
  CellAxis thrust_axis = CellAxis::kTx;
  double thrust_sign = 1.0;   // sign of thrust × arm on thrust_axis
  double torque_sign = 1.0;   // sign of the drag torque on Tz
  double force_noise_N = 0.0025;
  double torque_noise_Nm = 1.0e-4;
  double bias_initial_N = 0.05;       // |initial offset| per force axis
  double bias_initial_Nm = 0.002;     // |initial offset| per torque axis
  double bias_drift_N_per_s = 2.0e-5;
  double bias_drift_Nm_per_s = 1.0e-6;

  // Power sensor and tachometer noise.
  double power_voltage_noise_V = 0.005;
  double power_current_noise_rel = 0.005;
  double power_current_noise_A = 0.002;
  double tach_noise_rad_per_s = 25.0;
};

// Reads [sim]; every error names the key and its line:column in `source`.
Result<SimParams> ParseSimParams(const toml::table& sim, const std::string& source);

// The seed of one run of a simulated campaign: every run draws its own noise
// and load-cell bias, fixed by the campaign's seed (the rig's [sim] seed) and
// the run's key (its configuration id), so re-running or resuming a campaign
// reproduces each run whatever ran before it. 63 bits.
uint64_t RunSeed(uint64_t campaign_seed, std::string_view run_key);

// Simulated time 0 of a reproducible session (2000-01-01T00:00:00Z): a sim
// clock that does not start at the host's time makes the same plan and seed
// give bit-identical logs.
inline constexpr int64_t kReproducibleEpochUtime = 946684800LL * 1000000LL;

}  // namespace samara::sim
