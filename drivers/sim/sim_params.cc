#include "drivers/sim/sim_params.h"

#include <cmath>
#include <initializer_list>
#include <numbers>

#include "drivers/common/toml_settings.h"

namespace samara::sim {

const char* PayloadName(Payload payload) {
  switch (payload) {
    case Payload::kWing: return "wing";
    case Payload::kProp: return "prop";
    case Payload::kHil: return "hil";
  }
  return "unknown";
}

namespace {

const toml::table* SubTable(const toml::table& sim, std::string_view key) {
  const toml::node* node = sim.get(key);
  return node != nullptr ? node->as_table() : nullptr;
}


}  // namespace

uint64_t RunSeed(uint64_t campaign_seed, std::string_view run_key) {
  // FNV-1a of the key, mixed with the seed through splitmix64's finalizer.
  uint64_t h = 1469598103934665603ull;
  for (unsigned char ch : run_key) h = (h ^ ch) * 1099511628211ull;
  uint64_t z = campaign_seed ^ (h + 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  z ^= z >> 31;
  return z & 0x7fffffffffffffffull;
}

Result<SimParams> ParseSimParams(const toml::table& sim, const std::string& source) {
  SimParams p;
  SAMARA_RETURN_IF_ERROR(CheckKeys(sim, source, "sim",
                                   {"payload", "seed", "time_scale", "rho", "C_L0", "C_L1", "C_D0",
                                    "C_D1", "wing", "motor", "propeller", "turntable", "load_cell",
                                    "power", "tachometer"}));
  for (std::string_view sub : {"wing", "motor", "propeller", "turntable", "load_cell", "power", "tachometer"}) {
    const toml::node* node = sim.get(sub);
    if (node != nullptr && !node->is_table()) {
      return InvalidArgumentError(WhereIs(node, source) + "sim." + std::string(sub) + ": expected a table");
    }
  }
  SettingsReader top(sim, source, "sim");
  std::string payload;
  SAMARA_ASSIGN_OR_RETURN(payload, top.String("payload", "wing"));
  if (payload == "wing") p.payload = Payload::kWing;
  else if (payload == "prop") p.payload = Payload::kProp;
  else if (payload == "hil") p.payload = Payload::kHil;
  else return InvalidArgumentError(top.Where("payload") + ": expected \"wing\", \"prop\" or \"hil\", got \"" + payload + "\"");
  int64_t seed = 0;
  SAMARA_ASSIGN_OR_RETURN(seed, top.Int("seed", 1, 0, std::numeric_limits<int64_t>::max()));
  p.seed = static_cast<uint64_t>(seed);
  SAMARA_ASSIGN_OR_RETURN(p.time_scale, top.PositiveDouble("time_scale", 1.0, /*allow_zero=*/true));
  SAMARA_ASSIGN_OR_RETURN(p.rho_kg_per_m3, top.PositiveDouble("rho", p.rho_kg_per_m3));
  SAMARA_ASSIGN_OR_RETURN(p.C_L0, top.Double("C_L0", p.C_L0));
  SAMARA_ASSIGN_OR_RETURN(p.C_L1, top.Double("C_L1", p.C_L1));
  SAMARA_ASSIGN_OR_RETURN(p.C_D0, top.Double("C_D0", p.C_D0));
  SAMARA_ASSIGN_OR_RETURN(p.C_D1, top.Double("C_D1", p.C_D1));

  const bool needs_wing = p.payload != Payload::kProp;
  if (const toml::table* t = SubTable(sim, "wing")) {
    SAMARA_RETURN_IF_ERROR(CheckKeys(*t, source, "sim.wing", {"name", "r_m", "chord_m", "beta_deg"}));
    SettingsReader w(*t, source, "sim.wing");
    SAMARA_ASSIGN_OR_RETURN(p.wing_name, w.String("name", p.wing_name));
    SAMARA_ASSIGN_OR_RETURN(p.wing_r_m, w.DoubleArray("r_m"));
    SAMARA_ASSIGN_OR_RETURN(p.wing_chord_m, w.DoubleArray("chord_m"));
    if (p.wing_r_m.size() != p.wing_chord_m.size()) {
      return InvalidArgumentError(w.Where("chord_m") + ": needs one chord per r_m station");
    }
    double beta_deg = 0.0;
    SAMARA_ASSIGN_OR_RETURN(beta_deg, w.Double("beta_deg", 0.0));
    if (beta_deg < 0.0 || beta_deg > 90.0) return OutOfRangeError(w.Where("beta_deg") + ": must be in [0, 90]");
    p.beta_rad = beta_deg * std::numbers::pi / 180.0;
  } else if (needs_wing) {
    return NotFoundError(top.WhereTable() + ": payload \"" + payload + "\" needs a [sim.wing] table");
  }
  if (const toml::table* t = SubTable(sim, "motor")) {
    SAMARA_RETURN_IF_ERROR(CheckKeys(*t, source, "sim.motor", {"k_m", "R_m", "count", "channel", "time_constant_s"}));
    SettingsReader m(*t, source, "sim.motor");
    SAMARA_ASSIGN_OR_RETURN(p.k_m_V_s_per_rad, m.PositiveDouble("k_m", p.k_m_V_s_per_rad));
    SAMARA_ASSIGN_OR_RETURN(p.R_m_ohm, m.PositiveDouble("R_m", p.R_m_ohm));
    int64_t v = 0;
    SAMARA_ASSIGN_OR_RETURN(v, m.Int("count", p.motor_count, 1, 8));
    p.motor_count = static_cast<int>(v);
    SAMARA_ASSIGN_OR_RETURN(v, m.Int("channel", p.motor_channel, 1, 2));
    p.motor_channel = static_cast<int>(v);
    SAMARA_ASSIGN_OR_RETURN(p.motor_time_constant_s, m.PositiveDouble("time_constant_s", p.motor_time_constant_s));
  }
  if (const toml::table* t = SubTable(sim, "propeller")) {
    SAMARA_RETURN_IF_ERROR(CheckKeys(*t, source, "sim.propeller", {"c1", "c2", "c3", "kappa_p", "r_p", "r_m", "k_d"}));
    SettingsReader m(*t, source, "sim.propeller");
    SAMARA_ASSIGN_OR_RETURN(p.c1, m.PositiveDouble("c1", p.c1));
    SAMARA_ASSIGN_OR_RETURN(p.c2, m.PositiveDouble("c2", p.c2));
    SAMARA_ASSIGN_OR_RETURN(p.c3, m.PositiveDouble("c3", p.c3));
    SAMARA_ASSIGN_OR_RETURN(p.kappa_p, m.PositiveDouble("kappa_p", p.kappa_p, true));
    SAMARA_ASSIGN_OR_RETURN(p.r_p_m, m.PositiveDouble("r_p", p.r_p_m));
    SAMARA_ASSIGN_OR_RETURN(p.r_m_m, m.PositiveDouble("r_m", p.r_m_m));
    SAMARA_ASSIGN_OR_RETURN(p.k_d_N_m_s2, m.PositiveDouble("k_d", p.k_d_N_m_s2, true));
  }
  if (const toml::table* t = SubTable(sim, "turntable")) {
    SAMARA_RETURN_IF_ERROR(CheckKeys(*t, source, "sim.turntable", {"time_constant_s", "rate_noise_rad_per_s"}));
    SettingsReader m(*t, source, "sim.turntable");
    SAMARA_ASSIGN_OR_RETURN(p.turntable_time_constant_s, m.PositiveDouble("time_constant_s", p.turntable_time_constant_s));
    SAMARA_ASSIGN_OR_RETURN(p.turntable_rate_noise_rad_per_s, m.PositiveDouble("rate_noise_rad_per_s", p.turntable_rate_noise_rad_per_s, true));
  }
  if (const toml::table* t = SubTable(sim, "load_cell")) {
    SAMARA_RETURN_IF_ERROR(CheckKeys(*t, source, "sim.load_cell",
                                     {"arm_m", "thrust_axis", "thrust_sign", "torque_sign", "force_noise_N",
                                      "torque_noise_Nm", "bias_initial_N", "bias_initial_Nm",
                                      "bias_drift_N_per_s", "bias_drift_Nm_per_s"}));
    SettingsReader m(*t, source, "sim.load_cell");
    SAMARA_ASSIGN_OR_RETURN(p.arm_m, m.PositiveDouble("arm_m", p.arm_m));
    std::string axis;
    SAMARA_ASSIGN_OR_RETURN(axis, m.String("thrust_axis", "Tx"));
    if (axis == "Tx") p.thrust_axis = CellAxis::kTx;
    else if (axis == "Ty") p.thrust_axis = CellAxis::kTy;
    else return InvalidArgumentError(m.Where("thrust_axis") + ": expected \"Tx\" or \"Ty\"");
    for (auto [key, out] : {std::pair<std::string_view, double*>{"thrust_sign", &p.thrust_sign},
                            {"torque_sign", &p.torque_sign}}) {
      SAMARA_ASSIGN_OR_RETURN(*out, m.Double(key, *out));
      if (*out != 1.0 && *out != -1.0) return InvalidArgumentError(m.Where(key) + ": must be 1 or -1");
    }
    SAMARA_ASSIGN_OR_RETURN(p.force_noise_N, m.PositiveDouble("force_noise_N", p.force_noise_N, true));
    SAMARA_ASSIGN_OR_RETURN(p.torque_noise_Nm, m.PositiveDouble("torque_noise_Nm", p.torque_noise_Nm, true));
    SAMARA_ASSIGN_OR_RETURN(p.bias_initial_N, m.PositiveDouble("bias_initial_N", p.bias_initial_N, true));
    SAMARA_ASSIGN_OR_RETURN(p.bias_initial_Nm, m.PositiveDouble("bias_initial_Nm", p.bias_initial_Nm, true));
    SAMARA_ASSIGN_OR_RETURN(p.bias_drift_N_per_s, m.PositiveDouble("bias_drift_N_per_s", p.bias_drift_N_per_s, true));
    SAMARA_ASSIGN_OR_RETURN(p.bias_drift_Nm_per_s, m.PositiveDouble("bias_drift_Nm_per_s", p.bias_drift_Nm_per_s, true));
  }
  if (const toml::table* t = SubTable(sim, "power")) {
    SAMARA_RETURN_IF_ERROR(CheckKeys(*t, source, "sim.power", {"voltage_noise_V", "current_noise_rel", "current_noise_A"}));
    SettingsReader m(*t, source, "sim.power");
    SAMARA_ASSIGN_OR_RETURN(p.power_voltage_noise_V, m.PositiveDouble("voltage_noise_V", p.power_voltage_noise_V, true));
    SAMARA_ASSIGN_OR_RETURN(p.power_current_noise_rel, m.PositiveDouble("current_noise_rel", p.power_current_noise_rel, true));
    SAMARA_ASSIGN_OR_RETURN(p.power_current_noise_A, m.PositiveDouble("current_noise_A", p.power_current_noise_A, true));
  }
  if (const toml::table* t = SubTable(sim, "tachometer")) {
    SAMARA_RETURN_IF_ERROR(CheckKeys(*t, source, "sim.tachometer", {"noise_rad_per_s"}));
    SettingsReader m(*t, source, "sim.tachometer");
    SAMARA_ASSIGN_OR_RETURN(p.tach_noise_rad_per_s, m.PositiveDouble("noise_rad_per_s", p.tach_noise_rad_per_s, true));
  }
  return p;
}

}  // namespace samara::sim
