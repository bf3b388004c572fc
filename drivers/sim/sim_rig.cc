#include "drivers/sim/sim_rig.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "lib/models/wing_geometry.h"

namespace samara::sim {

Result<std::unique_ptr<SimRig>> SimRig::Create(const SimParams& params, int64_t epoch_utime) {
  std::unique_ptr<SimRig> rig(new SimRig(params, epoch_utime));
  SAMARA_RETURN_IF_ERROR(rig->Init());
  return rig;
}

SimRig::SimRig(const SimParams& params, int64_t epoch_utime)
    : params_(params), epoch_utime_(epoch_utime) {}

Status SimRig::Init() {
  const bool has_wing = params_.payload != Payload::kProp;
  const bool has_prop = params_.payload != Payload::kWing;
  if (has_wing) {
    Result<models::WingGeometry> geometry =
        models::WingGeometry::FromStations(params_.wing_name, params_.wing_r_m, params_.wing_chord_m);
    if (!geometry.ok()) return InvalidArgumentError("sim.wing: " + geometry.status().message());
    const models::LiftDragCoefficients<double> k{params_.C_L0, params_.C_L1, params_.C_D0, params_.C_D1};
    Result<models::WingCoefficients<double>> c =
        models::PredictWingCoefficients(*geometry, k, params_.beta_rad, params_.rho_kg_per_m3);
    if (!c.ok()) return InvalidArgumentError("sim.wing: " + c.status().message());
    wing_ = *c;
  }
  motor_ = {params_.k_m_V_s_per_rad, params_.R_m_ohm};
  prop_ = {params_.c1, params_.c2, params_.c3, params_.kappa_p};
  prop_spec_ = {params_.r_p_m, params_.rho_kg_per_m3};
  if (has_prop) {
    SAMARA_RETURN_IF_ERROR(models::ValidateMotor(motor_));
    SAMARA_RETURN_IF_ERROR(models::ValidatePropellerCoefficients(prop_));
    SAMARA_RETURN_IF_ERROR(models::ValidatePropellerSpec(prop_spec_));
  }
  // Bias offsets and drift rates of the six axes, random signs and sizes up
  // to the configured magnitudes, fixed by the seed.
  std::mt19937_64 gen = MakeGenerator("load_cell_bias");
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int i = 0; i < 6; ++i) {
    const bool force = i < 3;
    bias0_[i] = unit(gen) * (force ? params_.bias_initial_N : params_.bias_initial_Nm);
    drift_per_s_[i] = unit(gen) * (force ? params_.bias_drift_N_per_s : params_.bias_drift_Nm_per_s);
  }
  return Status::Ok();
}

std::mt19937_64 SimRig::MakeGenerator(const std::string& stream_name) const {
  // FNV-1a of the name mixed with the seed: the same (seed, name) always
  // gives the same stream, whatever order the devices were created in.
  uint64_t h = 1469598103934665603ull;
  for (unsigned char ch : stream_name) h = (h ^ ch) * 1099511628211ull;
  std::seed_seq seq{static_cast<uint32_t>(params_.seed), static_cast<uint32_t>(params_.seed >> 32),
                    static_cast<uint32_t>(h), static_cast<uint32_t>(h >> 32)};
  return std::mt19937_64(seq);
}

void SimRig::AddStream(SimStream* stream, double rate_Hz) {
  stream->rate_Hz_ = rate_Hz;
  stream->start_us_ = now_us_;
  stream->index_ = 1;
  stream->due_us_ = now_us_ + static_cast<int64_t>(std::llround(1e6 / rate_Hz));
  streams_.push_back(stream);
}

void SimRig::RemoveStream(SimStream* stream) {
  streams_.erase(std::remove(streams_.begin(), streams_.end(), stream), streams_.end());
}

double SimRig::OutputVoltage(int channel) const {
  if (!output_on_) return 0.0;
  const SimSupplyChannel& ch = supply_[channel - 1];
  const bool drives_motors = params_.payload != Payload::kWing && channel == params_.motor_channel;
  if (!drives_motors) return ch.set_voltage_V;  // open output
  // Constant-current mode: i = (u − k_m ω)/R_m per motor may not exceed
  // the limit shared by the motors in parallel.
  const double n = params_.motor_count;
  const double u_cc = ch.set_current_A / n * params_.R_m_ohm + params_.k_m_V_s_per_rad * motor_omega_rad_per_s_;
  return std::clamp(std::min(ch.set_voltage_V, u_cc), 0.0, ch.set_voltage_V);
}

double SimRig::OutputCurrent(int channel) const {
  if (!output_on_) return 0.0;
  const bool drives_motors = params_.payload != Payload::kWing && channel == params_.motor_channel;
  if (!drives_motors) return 0.0;
  const double u = OutputVoltage(channel);
  const double i = models::MotorCurrentA(motor_, u, motor_omega_rad_per_s_);
  return std::max(0.0, i) * params_.motor_count;
}

void SimRig::UpdateMotorTarget() {
  motor_omega_target_rad_per_s_ = 0.0;
  if (params_.payload == Payload::kWing) return;
  const double u = OutputVoltage(params_.motor_channel);
  const double v_s = std::abs(turntable_.rate_rad_per_s) * params_.r_m_m;
  if (u > 1e-6) {
    Result<models::MotorPropellerState<double>> s = models::SolveMotorPropeller(motor_, prop_, prop_spec_, u, v_s);
    if (s.ok()) motor_omega_target_rad_per_s_ = s->omega_rad_per_s;
  }
}

void SimRig::Integrate(int64_t to_us) {
  // Exact solutions of the first-order loops over the interval, inputs held.
  const double dt = (to_us - now_us_) * 1e-6;
  if (dt <= 0.0) return;
  SimTurntableTruth& tt = turntable_;
  const double tau = params_.turntable_time_constant_s;
  const double e = std::exp(-dt / tau);
  if (ramp_rad_per_s2_ > 0.0) {
    const double step = ramp_rad_per_s2_ * dt;
    tt.commanded_rate_rad_per_s +=
        std::clamp(ramp_target_rad_per_s_ - tt.commanded_rate_rad_per_s, -step, step);
  }
  const double w0 = tt.rate_rad_per_s, wc = turntable_stalled_ ? 0.0 : tt.commanded_rate_rad_per_s;
  tt.angle_rad += wc * dt + (w0 - wc) * tau * (1.0 - e);
  tt.rate_rad_per_s = wc + (w0 - wc) * e;
  if (params_.payload != Payload::kWing) {
    const double em = std::exp(-dt / params_.motor_time_constant_s);
    motor_omega_rad_per_s_ = motor_omega_target_rad_per_s_ + (motor_omega_rad_per_s_ - motor_omega_target_rad_per_s_) * em;
    const double v_s = std::abs(tt.rate_rad_per_s) * params_.r_m_m;
    prop_thrust_N_ = motor_omega_rad_per_s_ > 0.0
                         ? std::max(0.0, models::PropellerThrustN(prop_, motor_omega_rad_per_s_, v_s, prop_spec_))
                         : 0.0;
  }
  now_us_ = to_us;
}

void SimRig::AdvanceTo(int64_t t_us) {
  constexpr int64_t kMotorUpdateUs = 1000;
  while (now_us_ < t_us) {
    int64_t next = t_us;
    for (SimStream* s : streams_) next = std::min(next, s->due_us_);
    // The motor steady state depends on the free stream; refresh it each ms.
    if (params_.payload != Payload::kWing) {
      if (last_motor_update_us_ < 0 || now_us_ - last_motor_update_us_ >= kMotorUpdateUs) {
        UpdateMotorTarget();
        last_motor_update_us_ = now_us_;
      }
      next = std::min(next, last_motor_update_us_ + kMotorUpdateUs);
    }
    next = std::max(next, now_us_);
    Integrate(next);
    now_us_ = next;
    // Emit in registration order; a stream may be due several times only if
    // its rate exceeds 1 MHz, which settings forbid.
    for (size_t i = 0; i < streams_.size(); ++i) {
      SimStream* s = streams_[i];
      if (s->due_us_ <= now_us_) {
        s->Emit(s->due_us_);
        ++s->index_;
        s->due_us_ = s->start_us_ + static_cast<int64_t>(std::llround(s->index_ * 1e6 / s->rate_Hz_));
      }
    }
  }
}

std::array<double, 6> SimRig::CellLoad() const {
  std::array<double, 6> w{};
  const double omega = turntable_.rate_rad_per_s;
  const double omega2 = omega * omega;
  const double omega2_signed = omega * std::abs(omega);
  switch (params_.payload) {
    case Payload::kWing: {
      const double thrust = wing_.C_T * omega2;
      w[2] = thrust;
      w[static_cast<int>(params_.thrust_axis)] = params_.thrust_sign * thrust * params_.arm_m;
      w[5] = params_.torque_sign * wing_.C_Q * omega2_signed;
      break;
    }
    case Payload::kProp:
      w[5] = params_.torque_sign * (2.0 * params_.r_m_m * prop_thrust_N_ - params_.k_d_N_m_s2 * omega2_signed);
      break;
    case Payload::kHil:
      w[2] = wing_.C_T * omega2;
      w[5] = params_.torque_sign * (2.0 * params_.r_m_m * prop_thrust_N_ -
                                    (wing_.C_Q + params_.k_d_N_m_s2) * omega2_signed);
      break;
  }
  return w;
}

std::array<double, 6> SimRig::RawCell() const {
  std::array<double, 6> w = CellLoad();
  const double t = now_s();
  for (int i = 0; i < 6; ++i) w[i] += bias0_[i] + drift_per_s_[i] * t;
  return w;
}

std::array<double, 6> SimRig::CellReading() const {
  std::array<double, 6> w = RawCell();
  for (int i = 0; i < 6; ++i) w[i] -= software_bias_[i];
  return w;
}

}  // namespace samara::sim
