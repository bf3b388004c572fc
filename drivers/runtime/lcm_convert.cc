#include "drivers/runtime/lcm_convert.h"

namespace samara::runtime {

void ToLcm(const drivers::ForceTorqueSample& s, samara::force_torque_t* m) {
  m->utime = s.time.sample_utime;
  m->receive_utime = s.time.receive_utime;
  m->sequence = static_cast<int32_t>(s.sequence);
  m->ft_sequence = static_cast<int32_t>(s.ft_sequence);
  m->status = static_cast<int32_t>(s.status);
  for (int i = 0; i < 3; ++i) {
    m->force[i] = s.force_N[i];
    m->torque[i] = s.torque_Nm[i];
  }
  if (s.gauge_V) {
    m->num_gauges = 6;
    m->gauge_volts.resize(6);  // no allocation once the capacity is there
    for (int i = 0; i < 6; ++i) m->gauge_volts[i] = (*s.gauge_V)[i];
  } else {
    m->num_gauges = 0;
    m->gauge_volts.clear();
  }
}

void ToLcm(const drivers::PowerSample& s, samara::power_t* m) {
  m->utime = s.time.sample_utime;
  m->receive_utime = s.time.receive_utime;
  m->sequence = static_cast<int32_t>(s.sequence);
  m->voltage_V = s.voltage_V;
  m->current_A = s.current_A;
}

void ToLcm(const drivers::TachometerSample& s, samara::tachometer_t* m) {
  m->utime = s.time.sample_utime;
  m->receive_utime = s.time.receive_utime;
  m->omega_rad_per_s = s.omega_rad_per_s;
}

void ToLcm(const drivers::TurntableState& s, samara::turntable_state_t* m) {
  m->utime = s.time.sample_utime;
  m->receive_utime = s.time.receive_utime;
  m->angle_rad = s.angle_rad;
  m->rate_rad_per_s = s.rate_rad_per_s;
  m->commanded_rate_rad_per_s = s.commanded_rate_rad_per_s;
  m->fault_flags = static_cast<int32_t>(s.fault_flags);
}

void ToLcm(const drivers::SupplyChannelState& s, samara::supply_state_t* m) {
  m->utime = s.time.sample_utime;
  m->receive_utime = s.time.receive_utime;
  m->channel = static_cast<int8_t>(s.channel);
  m->set_voltage_V = s.set_voltage_V;
  m->set_current_A = s.set_current_A;
  m->measured_voltage_V = s.measured_voltage_V;
  m->measured_current_A = s.measured_current_A;
  m->output_on = s.output_on;
}

}  // namespace samara::runtime
