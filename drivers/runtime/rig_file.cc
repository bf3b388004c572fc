#include "drivers/runtime/rig_file.h"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "drivers/common/toml_settings.h"

namespace samara::runtime {

using sim::SettingsReader;
using sim::CheckKeys;
using sim::WhereIs;

const char* DeviceKindName(DeviceKind kind) {
  switch (kind) {
    case DeviceKind::kForceTorque: return "force_torque";
    case DeviceKind::kTurntable: return "turntable";
    case DeviceKind::kSupply: return "supply";
    case DeviceKind::kPower: return "power";
    case DeviceKind::kTachometer: return "tachometer";
  }
  return "unknown";
}

double Experiment::DurationS() const {
  double per = 0.0;
  for (const ExperimentStep& s : steps) per += s.settle_s + s.measure_s;
  return rest_s + repeats * per + end_rest_s;
}

const DeviceSpec* RigFile::Find(DeviceKind kind) const {
  for (const DeviceSpec& d : devices) {
    if (d.kind == kind) return &d;
  }
  return nullptr;
}

namespace {

Result<const toml::table*> OptionalTable(const toml::table& parent, std::string_view key,
                                         const std::string& source) {
  const toml::node* node = parent.get(key);
  if (node == nullptr) return static_cast<const toml::table*>(nullptr);
  if (!node->is_table()) return InvalidArgumentError(WhereIs(node, source) + std::string(key) + ": expected a table");
  return node->as_table();
}

Result<SafetyLimits> ParseLimits(const toml::table& t, const std::string& source) {
  SAMARA_RETURN_IF_ERROR(CheckKeys(t, source, "limits",
                                   {"max_turntable_rate_rad_per_s", "max_turntable_accel_rad_per_s2",
                                    "max_supply_voltage_V", "max_supply_current_A", "command_timeout_s",
                                    "start_command_guard"}));
  SettingsReader r(t, source, "limits");
  // Every limit must be written down: a rig file that forgets one must not
  // inherit a default it never saw.
  for (std::string_view key : {"max_turntable_rate_rad_per_s", "max_turntable_accel_rad_per_s2",
                               "max_supply_voltage_V", "max_supply_current_A", "command_timeout_s"}) {
    if (!r.Has(key)) return NotFoundError(r.WhereTable() + ": missing key '" + std::string(key) + "'");
  }
  SafetyLimits l;
  SAMARA_ASSIGN_OR_RETURN(l.max_turntable_rate_rad_per_s, r.PositiveDouble("max_turntable_rate_rad_per_s", 0, true));
  SAMARA_ASSIGN_OR_RETURN(l.max_turntable_accel_rad_per_s2, r.PositiveDouble("max_turntable_accel_rad_per_s2", 0));
  SAMARA_ASSIGN_OR_RETURN(l.max_supply_voltage_V, r.PositiveDouble("max_supply_voltage_V", 0, true));
  SAMARA_ASSIGN_OR_RETURN(l.max_supply_current_A, r.PositiveDouble("max_supply_current_A", 0, true));
  SAMARA_ASSIGN_OR_RETURN(l.command_timeout_s, r.PositiveDouble("command_timeout_s", 0));
  SAMARA_ASSIGN_OR_RETURN(l.start_command_guard, r.Bool("start_command_guard", true));
  return l;
}

Result<Trips> ParseTrips(const toml::table& t, const std::string& source) {
  SAMARA_RETURN_IF_ERROR(
      CheckKeys(t, source, "trips",
                {"supply_current_A", "supply_voltage_V", "load_cell_force_fraction",
                 "load_cell_torque_fraction", "turntable_rate_error_rad_per_s",
                 "turntable_rate_error_s", "power_current_A"}));
  SettingsReader r(t, source, "trips");
  Trips trips;
  trips.where = WhereIs(&t, source);
  auto positive = [&](std::string_view key, std::optional<double>* out) -> Status {
    if (!r.Has(key)) return Status::Ok();
    Result<double> v = r.PositiveDouble(key, 0.0);
    if (!v.ok()) return v.status();
    *out = *v;
    return Status::Ok();
  };
  SAMARA_RETURN_IF_ERROR(positive("supply_current_A", &trips.supply_current_A));
  SAMARA_RETURN_IF_ERROR(positive("supply_voltage_V", &trips.supply_voltage_V));
  SAMARA_RETURN_IF_ERROR(positive("load_cell_force_fraction", &trips.force_fraction));
  SAMARA_RETURN_IF_ERROR(positive("load_cell_torque_fraction", &trips.torque_fraction));
  SAMARA_RETURN_IF_ERROR(
      positive("turntable_rate_error_rad_per_s", &trips.turntable_rate_error_rad_per_s));
  SAMARA_RETURN_IF_ERROR(positive("power_current_A", &trips.power_current_A));
  for (std::string_view key : {"load_cell_force_fraction", "load_cell_torque_fraction"}) {
    std::optional<double> v =
        key == "load_cell_force_fraction" ? trips.force_fraction : trips.torque_fraction;
    if (v && *v > 1.0) {
      return OutOfRangeError(
          r.Where(key) +
          fmt::format(": {} is beyond the cell's rated range (a fraction in (0, 1])", *v));
    }
  }
  if (r.Has("turntable_rate_error_s")) {
    if (!trips.turntable_rate_error_rad_per_s) {
      return InvalidArgumentError(r.Where("turntable_rate_error_s") +
                                  ": needs turntable_rate_error_rad_per_s");
    }
    SAMARA_ASSIGN_OR_RETURN(trips.turntable_rate_error_s,
                            r.PositiveDouble("turntable_rate_error_s", 0.5, true));
  }
  return trips;
}

Result<DeviceKind> ParseKind(const SettingsReader& r) {
  if (!r.Has("kind")) {
    return NotFoundError(r.WhereTable() +
                         ": missing key 'kind' (force_torque | turntable | supply | power | tachometer)");
  }
  std::string kind;
  SAMARA_ASSIGN_OR_RETURN(kind, r.String("kind", ""));
  for (DeviceKind k : {DeviceKind::kForceTorque, DeviceKind::kTurntable, DeviceKind::kSupply,
                       DeviceKind::kPower, DeviceKind::kTachometer}) {
    if (kind == DeviceKindName(k)) return k;
  }
  return InvalidArgumentError(r.Where("kind") + ": unknown device kind '" + kind +
                              "' (force_torque | turntable | supply | power | tachometer)");
}

Result<DeviceSpec> ParseDevice(const std::string& name, const toml::table& t, const std::string& source) {
  SettingsReader r(t, source, "devices." + name);
  DeviceSpec d;
  d.name = name;
  d.where = WhereIs(&t, source);
  SAMARA_ASSIGN_OR_RETURN(d.kind, ParseKind(r));
  if (!r.Has("uri")) return NotFoundError(r.WhereTable() + ": missing key 'uri'");
  SAMARA_ASSIGN_OR_RETURN(d.uri, r.String("uri", ""));
  d.uri_where = WhereIs(t.get("uri"), source);
  const size_t sep = d.uri.find("://");
  if (sep == std::string::npos || sep == 0) {
    return InvalidArgumentError(r.Where("uri") + ": '" + d.uri + "' is not a URI (scheme://...)");
  }
  d.scheme = d.uri.substr(0, sep);
  const bool polled = d.kind == DeviceKind::kTurntable || d.kind == DeviceKind::kSupply;
  const double default_rate = d.kind == DeviceKind::kTurntable ? 50.0 : 5.0;
  if (polled) {
    SAMARA_ASSIGN_OR_RETURN(d.publish_rate_Hz, r.PositiveDouble("publish_rate_Hz", default_rate));
    // The GPD-3303S needs ≈ 80 ms per query (docs/devices.md).
    if (d.kind == DeviceKind::kSupply && d.scheme == "gpd3303" && d.publish_rate_Hz > 10.0) {
      return OutOfRangeError(r.Where("publish_rate_Hz") + ": the GPD-3303S is polled at 10 Hz at most");
    }
    if (d.publish_rate_Hz > 1000.0) return OutOfRangeError(r.Where("publish_rate_Hz") + ": at most 1000 Hz");
  } else {
    if (r.Has("publish_rate_Hz")) {
      return InvalidArgumentError(r.Where("publish_rate_Hz") +
                                  ": a sensor publishes every sample; set its sample rate with rate_Hz");
    }
    SAMARA_ASSIGN_OR_RETURN(d.sensor_timeout_s, r.PositiveDouble("sensor_timeout_s", 1.0));
  }
  d.settings = t;
  return d;
}

// A phase longer than this is refused: beyond it the µs runtime clock and
// the phase arithmetic are no longer exact, and no bench runs a setpoint
// for weeks unattended.
Status CheckPhaseDuration(const SettingsReader& r, std::string_view key, double seconds) {
  if (seconds > kMaxPhaseS) {
    return OutOfRangeError(r.Where(key) + fmt::format(": {} s is longer than a phase may be ({} s, {:.1f} days)",
                                                      seconds, kMaxPhaseS, kMaxPhaseS / 86400.0));
  }
  return Status::Ok();
}

Result<Experiment> ParseExperiment(const toml::table& t, const std::string& source, const SafetyLimits& limits) {
  SAMARA_RETURN_IF_ERROR(CheckKeys(t, source, "experiment",
                                   {"kind", "config", "wing", "beta_deg", "rest_s", "end_rest_s", "repeats",
                                    "supply_channel", "current_limit_A", "steps"}));
  SettingsReader r(t, source, "experiment");
  Experiment e;
  SAMARA_ASSIGN_OR_RETURN(e.kind, r.String("kind", ""));
  if (r.Has("kind") && !IsRunKind(e.kind)) {
    return InvalidArgumentError(r.Where("kind") + fmt::format(": unknown run kind '{}' (wing, tare, motor, prop or hil)", e.kind));
  }
  SAMARA_ASSIGN_OR_RETURN(e.config, r.String("config", ""));
  SAMARA_ASSIGN_OR_RETURN(e.wing, r.String("wing", ""));
  std::optional<double> beta;
  SAMARA_ASSIGN_OR_RETURN(beta, r.OptionalDouble("beta_deg"));
  e.beta_deg = beta.value_or(std::numeric_limits<double>::quiet_NaN());
  SAMARA_ASSIGN_OR_RETURN(e.rest_s, r.PositiveDouble("rest_s", 5.0, true));
  SAMARA_ASSIGN_OR_RETURN(e.end_rest_s, r.PositiveDouble("end_rest_s", e.rest_s, true));
  SAMARA_RETURN_IF_ERROR(CheckPhaseDuration(r, "rest_s", e.rest_s));
  SAMARA_RETURN_IF_ERROR(CheckPhaseDuration(r, "end_rest_s", e.end_rest_s));
  int64_t v = 0;
  SAMARA_ASSIGN_OR_RETURN(v, r.Int("repeats", 1, 1, 1000));
  e.repeats = static_cast<int>(v);
  SAMARA_ASSIGN_OR_RETURN(v, r.Int("supply_channel", 1, 1, 2));
  e.supply_channel = static_cast<int>(v);
  e.supply_channel_where = WhereIs(r.Has("supply_channel") ? t.get("supply_channel") : &t, source);
  SAMARA_ASSIGN_OR_RETURN(e.current_limit_A, r.PositiveDouble("current_limit_A", limits.max_supply_current_A, true));
  if (e.current_limit_A > limits.max_supply_current_A) {
    return OutOfRangeError(r.Where("current_limit_A") + fmt::format(": {} A exceeds limits.max_supply_current_A = {} A",
                                                                    e.current_limit_A, limits.max_supply_current_A));
  }
  const toml::node* steps_node = t.get("steps");
  const toml::array* steps = steps_node != nullptr ? steps_node->as_array() : nullptr;
  if (steps == nullptr || steps->empty()) {
    return NotFoundError(r.WhereTable() + ": needs at least one [[experiment.steps]]");
  }
  for (size_t i = 0; i < steps->size(); ++i) {
    const toml::table* st = (*steps)[i].as_table();
    const std::string prefix = fmt::format("experiment.steps[{}]", i);
    if (st == nullptr) return InvalidArgumentError(WhereIs(&(*steps)[i], source) + prefix + ": expected a table");
    SAMARA_RETURN_IF_ERROR(CheckKeys(*st, source, prefix, {"rate_rad_per_s", "voltage_V", "settle_s", "measure_s"}));
    SettingsReader sr(*st, source, prefix);
    ExperimentStep s;
    s.where = WhereIs(st, source);
    SAMARA_ASSIGN_OR_RETURN(s.rate_rad_per_s, sr.Double("rate_rad_per_s", 0.0));
    SAMARA_ASSIGN_OR_RETURN(s.voltage_V, sr.OptionalDouble("voltage_V"));
    SAMARA_ASSIGN_OR_RETURN(s.settle_s, sr.PositiveDouble("settle_s", 5.0, true));
    SAMARA_ASSIGN_OR_RETURN(s.measure_s, sr.PositiveDouble("measure_s", 20.0));
    SAMARA_RETURN_IF_ERROR(CheckPhaseDuration(sr, "settle_s", s.settle_s));
    SAMARA_RETURN_IF_ERROR(CheckPhaseDuration(sr, "measure_s", s.measure_s));
    // Refused here, before anything moves.
    if (s.rate_rad_per_s < 0.0) {
      // Reduction and identification take Ω ≥ 0 (docs/models.md): a reversed
      // spin would run to its end and give data nothing can use.
      return OutOfRangeError(sr.Where("rate_rad_per_s") +
                             fmt::format(": {} rad/s is negative; a schedule turns one way only, rates >= 0 "
                                         "(reverse rotation is not supported)",
                                         s.rate_rad_per_s));
    }
    if (std::abs(s.rate_rad_per_s) > limits.max_turntable_rate_rad_per_s) {
      return OutOfRangeError(sr.Where("rate_rad_per_s") +
                             fmt::format(": {} rad/s exceeds limits.max_turntable_rate_rad_per_s = {} rad/s",
                                         s.rate_rad_per_s, limits.max_turntable_rate_rad_per_s));
    }
    if (s.voltage_V && (*s.voltage_V < 0.0 || *s.voltage_V > limits.max_supply_voltage_V)) {
      return OutOfRangeError(sr.Where("voltage_V") + fmt::format(": {} V outside [0, limits.max_supply_voltage_V = {} V]",
                                                                 *s.voltage_V, limits.max_supply_voltage_V));
    }
    if (s.voltage_V && *s.voltage_V > 0.0 && e.current_limit_A == 0.0) {
      return OutOfRangeError(sr.Where("voltage_V") +
                             fmt::format(": {} V with a current limit of 0 A (experiment.current_limit_A, default "
                                         "limits.max_supply_current_A): the supply could deliver no current",
                                         *s.voltage_V));
    }
    e.steps.push_back(s);
  }
  if (e.DurationS() > kMaxScheduleS) {
    return OutOfRangeError(r.WhereTable() + fmt::format(": the schedule lasts {:.3g} s, longer than {} s ({:.1f} years)",
                                                        e.DurationS(), kMaxScheduleS, kMaxScheduleS / 3.15576e7));
  }
  return e;
}

// The key file's path is relative to the rig file, so a rig folder moves whole.
Result<ControlSettings> ParseControl(const toml::table& t, const std::string& source) {
  SAMARA_RETURN_IF_ERROR(
      CheckKeys(t, source, "control", {"external", "key_file", "max_clock_skew_s"}));
  SettingsReader r(t, source, "control");
  ControlSettings c;
  c.where = WhereIs(&t, source);
  SAMARA_ASSIGN_OR_RETURN(c.external, r.Bool("external", false));
  SAMARA_ASSIGN_OR_RETURN(c.key_file, r.String("key_file", ""));
  SAMARA_ASSIGN_OR_RETURN(c.max_clock_skew_s, r.PositiveDouble("max_clock_skew_s", 0.1));
  if (c.max_clock_skew_s > 10.0) {
    return OutOfRangeError(
        r.Where("max_clock_skew_s") +
        fmt::format(": {} s; at most 10 s (synchronise the clocks instead)", c.max_clock_skew_s));
  }
  if (c.external && c.key_file.empty()) {
    return NotFoundError(
        r.WhereTable() +
        ": external = true needs key_file = \"PATH\" (make one with `samara key new PATH`)");
  }
  if (r.Has("key_file")) {
    c.key_file_where = WhereIs(t.get("key_file"), source);
    if (c.key_file.empty()) return InvalidArgumentError(r.Where("key_file") + ": empty path");
    const std::filesystem::path key(c.key_file);
    if (key.is_relative())
      c.key_file = (std::filesystem::path(source).parent_path() / key).string();
  }
  return c;
}

}  // namespace

Result<RigFile> ParseRigFile(std::string_view text, const std::string& source) {
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& err) {
    const auto& b = err.source().begin;
    return InvalidArgumentError(fmt::format("{}:{}:{}: {}", source, b.line, b.column, err.description()));
  }
  RigFile rig;
  rig.source = source;
  rig.text = std::string(text);
  SAMARA_RETURN_IF_ERROR(
      CheckKeys(root, source, "", {"rig", "limits", "devices", "sim", "experiment", "control", "trips"}));

  const toml::table* t = nullptr;
  SAMARA_ASSIGN_OR_RETURN(t, OptionalTable(root, "rig", source));
  if (t == nullptr) return NotFoundError(source + ": missing [rig] table");
  SAMARA_RETURN_IF_ERROR(CheckKeys(*t, source, "rig", {"name", "description"}));
  SettingsReader rr(*t, source, "rig");
  if (!rr.Has("name")) return NotFoundError(rr.WhereTable() + ": missing key 'name'");
  SAMARA_ASSIGN_OR_RETURN(rig.name, rr.String("name", ""));
  SAMARA_ASSIGN_OR_RETURN(rig.description, rr.String("description", ""));

  SAMARA_ASSIGN_OR_RETURN(t, OptionalTable(root, "limits", source));
  if (t == nullptr) return NotFoundError(source + ": missing [limits] table");
  SAMARA_ASSIGN_OR_RETURN(rig.limits, ParseLimits(*t, source));

  SAMARA_ASSIGN_OR_RETURN(t, OptionalTable(root, "devices", source));
  if (t == nullptr || t->empty()) return NotFoundError(source + ": missing [devices.NAME] tables");
  bool any_sim = false;
  for (const auto& [key, node] : *t) {
    const std::string name(key.str());
    if (!node.is_table()) return InvalidArgumentError(WhereIs(&node, source) + "devices." + name + ": expected a table");
    DeviceSpec d;
    SAMARA_ASSIGN_OR_RETURN(d, ParseDevice(name, *node.as_table(), source));
    for (const DeviceSpec& other : rig.devices) {
      if (other.kind == d.kind) {
        return InvalidArgumentError(d.where + "devices." + name + ": a second " + DeviceKindName(d.kind) +
                                    " device (the first is '" + other.name + "'); one of each kind per rig");
      }
    }
    any_sim = any_sim || d.scheme == "sim";
    rig.devices.push_back(std::move(d));
  }

  SAMARA_ASSIGN_OR_RETURN(t, OptionalTable(root, "sim", source));
  if (t != nullptr) {
    sim::SimParams p;
    SAMARA_ASSIGN_OR_RETURN(p, sim::ParseSimParams(*t, source));
    rig.sim = p;
  } else if (any_sim) {
    return NotFoundError(source + ": a sim:// device needs a [sim] table");
  }

  SAMARA_ASSIGN_OR_RETURN(t, OptionalTable(root, "trips", source));
  if (t != nullptr) {
    SAMARA_ASSIGN_OR_RETURN(rig.trips, ParseTrips(*t, source));
    const Trips& tr = rig.trips;
    auto needs = [&](bool set, DeviceKind kind, std::string_view key) -> Status {
      if (set && rig.Find(kind) == nullptr) {
        return FailedPreconditionError(tr.where + fmt::format("trips.{}: the rig has no {} device",
                                                              key, DeviceKindName(kind)));
      }
      return Status::Ok();
    };
    SAMARA_RETURN_IF_ERROR(
        needs(tr.supply_current_A.has_value(), DeviceKind::kSupply, "supply_current_A"));
    SAMARA_RETURN_IF_ERROR(
        needs(tr.supply_voltage_V.has_value(), DeviceKind::kSupply, "supply_voltage_V"));
    SAMARA_RETURN_IF_ERROR(
        needs(tr.force_fraction.has_value(), DeviceKind::kForceTorque, "load_cell_force_fraction"));
    SAMARA_RETURN_IF_ERROR(needs(tr.torque_fraction.has_value(), DeviceKind::kForceTorque,
                                 "load_cell_torque_fraction"));
    SAMARA_RETURN_IF_ERROR(needs(tr.turntable_rate_error_rad_per_s.has_value(),
                                 DeviceKind::kTurntable, "turntable_rate_error_rad_per_s"));
    SAMARA_RETURN_IF_ERROR(
        needs(tr.power_current_A.has_value(), DeviceKind::kPower, "power_current_A"));
  }

  SAMARA_ASSIGN_OR_RETURN(t, OptionalTable(root, "experiment", source));
  if (t != nullptr) {
    Experiment e;
    SAMARA_ASSIGN_OR_RETURN(e, ParseExperiment(*t, source, rig.limits));
    // Without a kind, a simulated rig's payload says what the run measures.
    if (e.kind.empty()) e.kind = rig.sim ? sim::PayloadName(rig.sim->payload) : "wing";
    bool moves = false, powers = false;
    for (const ExperimentStep& s : e.steps) {
      moves = moves || s.rate_rad_per_s != 0.0;
      powers = powers || s.voltage_V.has_value();
    }
    if (moves && rig.Find(DeviceKind::kTurntable) == nullptr) {
      return FailedPreconditionError(WhereIs(t, source) + "experiment: steps set a turntable rate but the rig has no turntable");
    }
    if (powers && rig.Find(DeviceKind::kSupply) == nullptr) {
      return FailedPreconditionError(WhereIs(t, source) + "experiment: steps set a voltage but the rig has no supply");
    }
    rig.experiment = std::move(e);
  }

  SAMARA_ASSIGN_OR_RETURN(t, OptionalTable(root, "control", source));
  if (t != nullptr) SAMARA_ASSIGN_OR_RETURN(rig.control, ParseControl(*t, source));
  return rig;
}

bool IsRunKind(std::string_view kind) {
  return kind == "wing" || kind == "tare" || kind == "motor" || kind == "prop" || kind == "hil";
}

Result<RigFile> LoadRigFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFoundError(path + ": cannot open rig file");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) return DataLossError(path + ": read error");
  return ParseRigFile(ss.str(), path);
}

}  // namespace samara::runtime
