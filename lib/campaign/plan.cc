#include "lib/campaign/plan.h"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "lib/common/csv_reader.h"

namespace samara::campaign {

#define PLAN_ASSIGN_OR_RETURN(lhs, expr)                  \
  do {                                                    \
    auto plan_result_ = (expr);                           \
    if (!plan_result_.ok()) return plan_result_.status(); \
    lhs = std::move(*plan_result_);                       \
  } while (0)

bool IsRunKind(std::string_view kind) {
  for (const char* k : kRunKinds) {
    if (kind == k) return true;
  }
  return false;
}

bool PlannedRun::moves() const {
  return std::any_of(steps.begin(), steps.end(),
                     [](const PlanStep& s) { return s.rate_rad_per_s != 0.0; });
}
bool PlannedRun::powers() const {
  return std::any_of(steps.begin(), steps.end(),
                     [](const PlanStep& s) { return s.voltage_V.has_value(); });
}
double PlannedRun::PlannedDurationS() const {
  double per = 0.0;
  for (const PlanStep& s : steps) per += s.settle_s + s.measure_s;
  return rest_s + repeats * per + end_rest_s;
}

const WingStations* Plan::Wing(const std::string& name) const {
  auto it = geometry.find(name);
  return it == geometry.end() ? nullptr : &it->second;
}
int Plan::CountPrompts() const {
  return static_cast<int>(std::count_if(runs.begin(), runs.end(),
                                        [](const PlannedRun& r) { return !r.prompt.empty(); }));
}
double Plan::PlannedDurationS() const {
  double s = 0.0;
  for (const PlannedRun& r : runs) s += r.PlannedDurationS();
  return s;
}

double RampTimeS(double from, double to, double accel) {
  return accel > 0.0 ? std::abs(to - from) / accel : 0.0;
}

namespace {

// Longest phase and longest run, as for a rig-file schedule.
constexpr double kMaxPhaseS = 1e6;
constexpr double kMaxRunS = 1e8;

std::string At(const toml::node* node, const std::string& source) {
  if (node == nullptr || !node->source().begin) return source + ": ";
  const auto& b = node->source().begin;
  return fmt::format("{}:{}:{}: ", source, b.line, b.column);
}

std::optional<double> AsNumber(const toml::node& node) {
  if (auto v = node.value_exact<double>()) return *v;
  if (auto v = node.value_exact<int64_t>()) return static_cast<double>(*v);
  return std::nullopt;
}

// "%g" without exponent surprises for pitches and rates: 10 → "10", 12.5 → "12.5".
std::string Num(double v) { return fmt::format("{:g}", v); }

// Typed reads of one table with messages naming file:line:column and key.
class Reader {
 public:
  Reader(const toml::table* table, std::string source, std::string prefix)
      : t_(table), source_(std::move(source)), prefix_(std::move(prefix)) {}

  bool Has(std::string_view key) const { return t_ != nullptr && t_->contains(key); }
  const toml::node* Node(std::string_view key) const {
    return t_ != nullptr ? t_->get(key) : nullptr;
  }
  std::string Path(std::string_view key) const {
    return prefix_.empty() ? std::string(key) : prefix_ + "." + std::string(key);
  }
  std::string Where(std::string_view key) const {
    const toml::node* n = Node(key);
    return At(n != nullptr ? n : t_, source_) + Path(key);
  }
  std::string WhereTable() const { return At(t_, source_) + prefix_; }
  const std::string& source() const { return source_; }
  const std::string& prefix() const { return prefix_; }
  const toml::table* table() const { return t_; }

  Status CheckKeys(std::initializer_list<std::string_view> known,
                   std::string_view hint = "") const {
    if (t_ == nullptr) return Status::Ok();
    for (const auto& [key, node] : *t_) {
      bool found = false;
      for (std::string_view k : known) found = found || key.str() == k;
      if (!found) {
        std::string list;
        for (std::string_view k : known) list += (list.empty() ? "" : ", ") + std::string(k);
        return InvalidArgumentError(
            At(&node, source_) + Path(key.str()) + ": unknown key" +
            (hint.empty() ? fmt::format(" (known: {})", list) : std::string(hint)));
      }
    }
    return Status::Ok();
  }

  Result<std::optional<double>> OptionalNumber(std::string_view key) const {
    const toml::node* n = Node(key);
    if (n == nullptr) return std::optional<double>();
    std::optional<double> v = AsNumber(*n);
    if (!v) return InvalidArgumentError(Where(key) + ": expected a number");
    if (!std::isfinite(*v)) return InvalidArgumentError(Where(key) + ": must be finite");
    return v;
  }
  // In [lo, hi]; `lo_open` excludes lo.
  Result<std::optional<double>> Bounded(std::string_view key, double lo, double hi, bool lo_open,
                                        std::string_view unit) const {
    std::optional<double> v;
    PLAN_ASSIGN_OR_RETURN(v, OptionalNumber(key));
    if (v && (*v < lo || (lo_open && *v == lo) || *v > hi)) {
      return OutOfRangeError(
          Where(key) + fmt::format(": {} {} must be {} {}{}", *v, unit, lo_open ? ">" : ">=", lo,
                                   hi < 1e300 ? fmt::format(" and <= {}", hi) : ""));
    }
    return v;
  }
  Result<std::optional<std::string>> OptionalString(std::string_view key) const {
    const toml::node* n = Node(key);
    if (n == nullptr) return std::optional<std::string>();
    auto v = n->value_exact<std::string>();
    if (!v) return InvalidArgumentError(Where(key) + ": expected a string");
    return std::optional<std::string>(*v);
  }
  Result<std::optional<int64_t>> OptionalInt(std::string_view key, int64_t lo, int64_t hi) const {
    const toml::node* n = Node(key);
    if (n == nullptr) return std::optional<int64_t>();
    auto v = n->value_exact<int64_t>();
    if (!v) return InvalidArgumentError(Where(key) + ": expected an integer");
    if (*v < lo || *v > hi)
      return OutOfRangeError(Where(key) + fmt::format(": {} must be in [{}, {}]", *v, lo, hi));
    return std::optional<int64_t>(*v);
  }
  // A number or an array of numbers (an empty array is an error).
  struct Listed {
    double value;
    std::string where;
  };
  Result<std::vector<Listed>> NumberList(std::string_view key, bool allow_scalar) const {
    const toml::node* n = Node(key);
    std::vector<Listed> out;
    if (n == nullptr) return out;
    if (const toml::array* a = n->as_array()) {
      if (a->empty()) return InvalidArgumentError(Where(key) + ": empty list");
      for (size_t i = 0; i < a->size(); ++i) {
        std::optional<double> v = AsNumber((*a)[i]);
        const std::string where = At(&(*a)[i], source_) + Path(key) + fmt::format("[{}]", i);
        if (!v) return InvalidArgumentError(where + ": expected a number");
        if (!std::isfinite(*v)) return InvalidArgumentError(where + ": must be finite");
        out.push_back({*v, where});
      }
      return out;
    }
    std::optional<double> v = AsNumber(*n);
    if (!v || !allow_scalar) {
      return InvalidArgumentError(Where(key) + (allow_scalar
                                                    ? ": expected a number or a list of numbers"
                                                    : ": expected a list of numbers"));
    }
    if (!std::isfinite(*v)) return InvalidArgumentError(Where(key) + ": must be finite");
    out.push_back({*v, Where(key)});
    return out;
  }

 private:
  const toml::table* t_;
  std::string source_;
  std::string prefix_;
};

// A key of a [[configs]] entry, else of [defaults].
struct Layered {
  const Reader& own;
  const Reader& defaults;
  const Reader& For(std::string_view key) const { return own.Has(key) ? own : defaults; }
  bool Has(std::string_view key) const { return own.Has(key) || defaults.Has(key); }
};

constexpr std::string_view kScheduleKeys[] = {
    "rest_s",          "end_rest_s", "repeats",   "supply_channel",
    "current_limit_A", "settle_s",   "measure_s", "rates_rad_per_s",
    "rate_rad_per_s",  "voltages_V", "voltage_V", "free_stream_m_per_s"};

bool ValidConfigId(const std::string& id) {
  if (id.empty() || id.size() > 100 || id[0] == '.' || id[0] == '-') return false;
  return std::all_of(id.begin(), id.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '-' || c == '.';
  });
}

std::string Capitalized(std::string s) {
  if (!s.empty() && s[0] >= 'a' && s[0] <= 'z') s[0] = static_cast<char>(s[0] - 'a' + 'A');
  return s;
}

Status CheckStations(const std::string& where, const WingStations& w) {
  if (w.r_m.size() != w.chord_m.size()) {
    return InvalidArgumentError(where + fmt::format("wing '{}': {} radii but {} chords", w.wing,
                                                    w.r_m.size(), w.chord_m.size()));
  }
  if (w.r_m.size() < 2) {
    return InvalidArgumentError(
        where + fmt::format("wing '{}' has {} station{}; it needs at least 2 (root and tip)",
                            w.wing, w.r_m.size(), w.r_m.size() == 1 ? "" : "s"));
  }
  bool any_chord = false;
  for (size_t i = 0; i < w.r_m.size(); ++i) {
    if (!(w.r_m[i] >= 0.0) || !std::isfinite(w.r_m[i])) {
      return OutOfRangeError(
          where + fmt::format("wing '{}': radius {} m must be finite and >= 0", w.wing, w.r_m[i]));
    }
    if (i > 0 && !(w.r_m[i] > w.r_m[i - 1])) {
      return OutOfRangeError(
          where + fmt::format("wing '{}': station {} m is not beyond the previous ({} m); list "
                              "stations root to tip",
                              w.wing, w.r_m[i], w.r_m[i - 1]));
    }
    if (!(w.chord_m[i] >= 0.0) || !std::isfinite(w.chord_m[i])) {
      return OutOfRangeError(where + fmt::format("wing '{}': chord {} m must be finite and >= 0",
                                                 w.wing, w.chord_m[i]));
    }
    any_chord = any_chord || w.chord_m[i] > 0.0;
  }
  if (!any_chord)
    return OutOfRangeError(where + fmt::format("wing '{}': zero chord everywhere", w.wing));
  return Status::Ok();
}

// The `sysid wing --geometry` CSV: wing,r,chord, each wing's stations
// together, root to tip.
Result<std::map<std::string, WingStations>> ReadGeometryCsv(const std::string& path,
                                                            const std::string& named_at) {
  Result<CsvTable> table = CsvTable::ReadFile(path);
  if (!table.ok())
    return Status(table.status().code(), named_at + "geometry: " + table.status().message());
  Result<std::vector<std::string>> names = table->RequireStringColumn("wing");
  if (!names.ok()) return names.status();
  Result<std::vector<double>> r = table->RequireColumn("r", ColumnCheck::kNonNegative);
  if (!r.ok()) return r.status();
  Result<std::vector<double>> chord = table->RequireColumn("chord", ColumnCheck::kNonNegative);
  if (!chord.ok()) return chord.status();
  std::map<std::string, WingStations> out;
  std::map<std::string, size_t> first_row;
  std::string previous;
  for (size_t row = 0; row < names->size(); ++row) {
    const std::string& name = (*names)[row];
    if (name != previous && out.count(name) > 0) {
      return InvalidArgumentError(table->Where(row) +
                                  fmt::format(": column 'wing': stations of wing '{}' resume "
                                              "after another wing's; keep each wing's stations "
                                              "together, root to tip",
                                              name));
    }
    WingStations& w = out[name];
    if (w.r_m.empty()) first_row[name] = row;
    if (!w.r_m.empty() && !((*r)[row] > w.r_m.back())) {
      return OutOfRangeError(table->Where(row) +
                             fmt::format(": column 'r': {} m is not beyond the previous station "
                                         "({} m) of wing '{}'; list stations root to tip",
                                         (*r)[row], w.r_m.back(), name));
    }
    w.wing = name;
    w.r_m.push_back((*r)[row]);
    w.chord_m.push_back((*chord)[row]);
    previous = name;
  }
  for (const auto& [name, w] : out)
    SAMARA_RETURN_IF_ERROR(CheckStations(table->Where(first_row[name]) + ": ", w));
  return out;
}

struct Parser {
  std::string source;
  std::string base_dir;
  toml::table root;
  Plan plan;
  SettleSpec settle;
  std::map<std::string, std::string> config_where;  // id → where first defined

  Status ParseCampaign() {
    const toml::node* n = root.get("campaign");
    if (n == nullptr)
      return NotFoundError(source + ":1:1: missing [campaign] table (name = \"...\")");
    if (!n->is_table()) return InvalidArgumentError(At(n, source) + "campaign: expected a table");
    Reader r(n->as_table(), source, "campaign");
    SAMARA_RETURN_IF_ERROR(r.CheckKeys({"name", "description", "geometry", "r_m"}));
    std::optional<std::string> s;
    PLAN_ASSIGN_OR_RETURN(s, r.OptionalString("name"));
    if (!s || s->empty()) return NotFoundError(r.WhereTable() + ": missing key 'name'");
    plan.name = *s;
    PLAN_ASSIGN_OR_RETURN(s, r.OptionalString("description"));
    plan.description = s.value_or("");
    PLAN_ASSIGN_OR_RETURN(plan.r_m_m, r.Bounded("r_m", 0.0, 10.0, true, "m"));

    std::optional<std::string> geometry_path;
    PLAN_ASSIGN_OR_RETURN(geometry_path, r.OptionalString("geometry"));
    const toml::node* inline_geometry = root.get("geometry");
    if (geometry_path && inline_geometry != nullptr) {
      return InvalidArgumentError(r.Where("geometry") +
                                  ": the geometry is given twice (here and in [geometry." +
                                  "NAME] tables at " + At(inline_geometry, source) + "); give one");
    }
    if (geometry_path) {
      if (geometry_path->empty()) return InvalidArgumentError(r.Where("geometry") + ": empty path");
      std::filesystem::path p(*geometry_path);
      if (p.is_relative() && !base_dir.empty()) p = std::filesystem::path(base_dir) / p;
      plan.geometry_file = p.lexically_normal().string();
      PLAN_ASSIGN_OR_RETURN(plan.geometry,
                            ReadGeometryCsv(plan.geometry_file, r.Where("geometry") + ": "));
    }
    if (inline_geometry != nullptr) SAMARA_RETURN_IF_ERROR(ParseInlineGeometry(inline_geometry));
    return Status::Ok();
  }

  Status ParseInlineGeometry(const toml::node* n) {
    if (!n->is_table())
      return InvalidArgumentError(At(n, source) + "geometry: expected [geometry.NAME] tables");
    for (const auto& [key, node] : *n->as_table()) {
      const std::string name(key.str());
      if (!node.is_table()) {
        return InvalidArgumentError(At(&node, source) + "geometry." + name +
                                    ": expected a table (r_m, chord_m)");
      }
      Reader r(node.as_table(), source, "geometry." + name);
      SAMARA_RETURN_IF_ERROR(r.CheckKeys({"r_m", "chord_m"}));
      WingStations w;
      w.wing = name;
      for (auto [k, out] :
           {std::pair<const char*, std::vector<double>*>{"r_m", &w.r_m}, {"chord_m", &w.chord_m}}) {
        if (!r.Has(k)) return NotFoundError(r.WhereTable() + ": missing key '" + k + "'");
        std::vector<Reader::Listed> v;
        PLAN_ASSIGN_OR_RETURN(v, r.NumberList(k, false));
        for (const auto& x : v) out->push_back(x.value);
      }
      SAMARA_RETURN_IF_ERROR(CheckStations(At(&node, source), w));
      plan.geometry[name] = std::move(w);
    }
    return Status::Ok();
  }

  Status ParseSettle() {
    const toml::node* n = root.get("settle");
    settle.where = At(n, source) + "settle";
    if (n == nullptr) return Status::Ok();
    if (!n->is_table()) return InvalidArgumentError(At(n, source) + "settle: expected a table");
    Reader r(n->as_table(), source, "settle");
    SAMARA_RETURN_IF_ERROR(
        r.CheckKeys({"mode", "timeout_s", "rate_tolerance_rad_per_s", "rate_tolerance_fraction",
                     "load_window_s", "load_drift_fraction", "load_drift_sigmas"}));
    std::optional<std::string> mode;
    PLAN_ASSIGN_OR_RETURN(mode, r.OptionalString("mode"));
    if (mode && *mode != "detect" && *mode != "fixed") {
      return InvalidArgumentError(r.Where("mode") +
                                  ": expected \"detect\" (from the data) or \"fixed\" (settle_s)");
    }
    settle.detect = mode.value_or("detect") == "detect";
    std::optional<double> v;
    PLAN_ASSIGN_OR_RETURN(v, r.Bounded("timeout_s", 0.0, kMaxPhaseS, true, "s"));
    if (v) settle.timeout_s = *v;
    struct Field {
      const char* key;
      double* out;
      bool open;
    };
    for (Field f : {Field{"rate_tolerance_rad_per_s", &settle.rate_tolerance_rad_per_s, false},
                    Field{"rate_tolerance_fraction", &settle.rate_tolerance_fraction, false},
                    Field{"load_window_s", &settle.load_window_s, true},
                    Field{"load_drift_fraction", &settle.load_drift_fraction, false},
                    Field{"load_drift_sigmas", &settle.load_drift_sigmas, false}}) {
      PLAN_ASSIGN_OR_RETURN(v, r.Bounded(f.key, 0.0, 1e6, f.open, ""));
      if (v) *f.out = *v;
    }
    if (settle.load_window_s * 2.0 > settle.timeout_s) {
      return OutOfRangeError(
          r.Where("load_window_s") +
          fmt::format(": two load windows ({} s each) do not fit in timeout_s = {} s",
                      settle.load_window_s, settle.timeout_s));
    }
    return Status::Ok();
  }

  Status ParseSimLoads() {
    const toml::node* n = root.get("sim");
    if (n == nullptr) return Status::Ok();
    if (!n->is_table()) return InvalidArgumentError(At(n, source) + "sim: expected a table");
    Reader r(n->as_table(), source, "sim");
    SAMARA_RETURN_IF_ERROR(r.CheckKeys({"loads"}));
    const toml::node* loads = r.Node("loads");
    if (loads == nullptr) return Status::Ok();
    if (!loads->is_table())
      return InvalidArgumentError(r.Where("loads") + ": expected [sim.loads.NAME] tables");
    for (const auto& [key, node] : *loads->as_table()) {
      const std::string name(key.str());
      if (!node.is_table())
        return InvalidArgumentError(At(&node, source) + "sim.loads." + name + ": expected a table");
      Reader lr(node.as_table(), source, "sim.loads." + name);
      SAMARA_RETURN_IF_ERROR(lr.CheckKeys({"c1", "c2", "c3", "kappa_p", "r_p"}));
      SimLoad l;
      l.where = At(&node, source);
      for (auto [k, out, open] : {std::tuple<const char*, double*, bool>{"c1", &l.c1, true},
                                  {"c2", &l.c2, true},
                                  {"c3", &l.c3, true},
                                  {"kappa_p", &l.kappa_p, false},
                                  {"r_p", &l.r_p, true}}) {
        if (!lr.Has(k)) return NotFoundError(lr.WhereTable() + ": missing key '" + k + "'");
        std::optional<double> v;
        PLAN_ASSIGN_OR_RETURN(v, lr.Bounded(k, 0.0, 1e6, open, ""));
        *out = *v;
      }
      plan.sim_loads[name] = l;
    }
    return Status::Ok();
  }

  Status ParseHil() {
    const toml::node* n = root.get("hil");
    if (n == nullptr) return Status::Ok();
    if (!n->is_table()) return InvalidArgumentError(At(n, source) + "hil: expected a table");
    Reader r(n->as_table(), source, "hil");
    SAMARA_RETURN_IF_ERROR(
        r.CheckKeys({"mass_kg", "gravity_m_per_s2", "force_tolerance_fraction",
                     "yaw_torque_tolerance_Nm", "hover_rate_rad_per_s", "hover_voltage_V"}));
    HilSpec h;
    h.where = At(n, source);
    std::optional<double> v;
    PLAN_ASSIGN_OR_RETURN(v, r.Bounded("mass_kg", 0.0, 1e3, true, "kg"));
    if (!v) return NotFoundError(r.WhereTable() + ": missing key 'mass_kg' (the robot's mass)");
    h.mass_kg = *v;
    PLAN_ASSIGN_OR_RETURN(v, r.Bounded("gravity_m_per_s2", 0.0, 100.0, true, "m/s^2"));
    h.gravity_m_per_s2 = v.value_or(h.gravity_m_per_s2);
    PLAN_ASSIGN_OR_RETURN(v, r.Bounded("force_tolerance_fraction", 0.0, 1.0, true, ""));
    h.force_tolerance_fraction = v.value_or(h.force_tolerance_fraction);
    PLAN_ASSIGN_OR_RETURN(v, r.Bounded("yaw_torque_tolerance_Nm", 0.0, 1e3, true, "N·m"));
    h.yaw_torque_tolerance_Nm = v.value_or(h.yaw_torque_tolerance_Nm);
    PLAN_ASSIGN_OR_RETURN(h.hover_rate_rad_per_s,
                          r.Bounded("hover_rate_rad_per_s", 0.0, 1e4, false, "rad/s"));
    PLAN_ASSIGN_OR_RETURN(h.hover_voltage_V, r.Bounded("hover_voltage_V", 0.0, 1e3, false, "V"));
    plan.hil = h;
    return Status::Ok();
  }

  // [hil] belongs to a plan with hil runs, and its hover setpoint to one of them.
  Status CheckHil() const {
    if (!plan.hil) return Status::Ok();
    const HilSpec& h = *plan.hil;
    bool any = false, hover = false;
    for (const PlannedRun& run : plan.runs) {
      if (run.kind != "hil") continue;
      any = true;
      for (const PlanStep& s : run.steps) {
        const bool rate = !h.hover_rate_rad_per_s || s.rate_rad_per_s == *h.hover_rate_rad_per_s;
        const bool volt = !h.hover_voltage_V || (s.voltage_V && *s.voltage_V == *h.hover_voltage_V);
        hover = hover || (rate && volt);
      }
    }
    if (!any) return InvalidArgumentError(h.where + "hil: the plan has no hil run");
    if (!hover) {
      return InvalidArgumentError(
          h.where + "hil: no hil step has the hover setpoint hover_rate_rad_per_s = " +
          (h.hover_rate_rad_per_s ? Num(*h.hover_rate_rad_per_s) : "any") +
          ", hover_voltage_V = " + (h.hover_voltage_V ? Num(*h.hover_voltage_V) : "any"));
    }
    return Status::Ok();
  }

  Status ParseResolvedInfo() {
    const toml::node* n = root.get("resolved");
    if (n == nullptr) return Status::Ok();
    if (!n->is_table()) return InvalidArgumentError(At(n, source) + "resolved: expected a table");
    Reader r(n->as_table(), source, "resolved");
    SAMARA_RETURN_IF_ERROR(r.CheckKeys({"plan_file", "geometry_file"}));
    std::optional<std::string> s;
    PLAN_ASSIGN_OR_RETURN(s, r.OptionalString("plan_file"));
    PLAN_ASSIGN_OR_RETURN(s, r.OptionalString("geometry_file"));
    if (s && plan.geometry_file.empty()) plan.geometry_file = *s;
    return Status::Ok();
  }

  // The setpoints of one entry: exactly one list form, its own or [defaults]'.
  Status ParseSteps(const Layered& l, const std::string& kind, std::vector<PlanStep>* steps) {
    const char* forms[] = {"rates_rad_per_s", "voltages_V", "free_stream_m_per_s", "steps"};
    const Reader* from = nullptr;
    const char* form = nullptr;
    for (const Reader* r : {&l.own, &l.defaults}) {
      for (const char* f : forms) {
        if (!r->Has(f)) continue;
        if (form != nullptr && from == r) {
          return InvalidArgumentError(
              r->Where(f) + fmt::format(": a second list of setpoints (with {}); give one of "
                                        "rates_rad_per_s, voltages_V, free_stream_m_per_s "
                                        "or [[configs.steps]]",
                                        r->Path(form)));
        }
        if (form == nullptr) {
          from = r;
          form = f;
        }
      }
      if (form != nullptr) break;
    }
    if (form == nullptr) {
      return NotFoundError(l.own.WhereTable() +
                           ": no setpoints; give rates_rad_per_s, voltages_V, "
                           "free_stream_m_per_s or [[configs.steps]] (here or in [defaults])");
    }
    double settle_s = 5.0, measure_s = 20.0;
    std::optional<double> v;
    PLAN_ASSIGN_OR_RETURN(v, l.For("settle_s").Bounded("settle_s", 0.0, kMaxPhaseS, false, "s"));
    if (v) settle_s = *v;
    PLAN_ASSIGN_OR_RETURN(v, l.For("measure_s").Bounded("measure_s", 0.0, kMaxPhaseS, true, "s"));
    if (v) measure_s = *v;

    const std::string f(form);
    if (f == "steps") {
      const toml::node* n = from->Node("steps");
      const toml::array* a = n->as_array();
      if (a == nullptr || a->empty())
        return InvalidArgumentError(from->Where("steps") + ": expected [[configs.steps]] tables");
      for (size_t i = 0; i < a->size(); ++i) {
        const toml::table* t = (*a)[i].as_table();
        const std::string prefix = from->Path("steps") + fmt::format("[{}]", i);
        if (t == nullptr)
          return InvalidArgumentError(At(&(*a)[i], source) + prefix + ": expected a table");
        Reader sr(t, source, prefix);
        SAMARA_RETURN_IF_ERROR(
            sr.CheckKeys({"rate_rad_per_s", "voltage_V", "settle_s", "measure_s"}));
        PlanStep s;
        s.where = At(t, source) + prefix;
        PLAN_ASSIGN_OR_RETURN(v, sr.OptionalNumber("rate_rad_per_s"));
        s.rate_rad_per_s = v.value_or(0.0);
        s.rate_where = sr.Where("rate_rad_per_s");
        PLAN_ASSIGN_OR_RETURN(s.voltage_V, sr.OptionalNumber("voltage_V"));
        s.voltage_where = sr.Where("voltage_V");
        PLAN_ASSIGN_OR_RETURN(v, sr.Bounded("settle_s", 0.0, kMaxPhaseS, false, "s"));
        s.settle_s = v.value_or(settle_s);
        PLAN_ASSIGN_OR_RETURN(v, sr.Bounded("measure_s", 0.0, kMaxPhaseS, true, "s"));
        s.measure_s = v.value_or(measure_s);
        steps->push_back(s);
      }
    } else {
      // The quantity the list does not set is one value for every step; it
      // may not be given beside the list that sets it.
      const char* list_sets = f == "voltages_V" ? "voltage_V" : "rate_rad_per_s";
      for (const Reader* r : {from, &l.own}) {
        if (r->Has(list_sets)) {
          return InvalidArgumentError(r->Where(list_sets) + ": set by " + from->Path(form) +
                                      " already");
        }
      }
      std::vector<Reader::Listed> list;
      PLAN_ASSIGN_OR_RETURN(list, from->NumberList(form, false));
      std::optional<double> rate, voltage;
      std::string rate_where, voltage_where;
      if (f != "voltages_V") {
        PLAN_ASSIGN_OR_RETURN(voltage, l.For("voltage_V").OptionalNumber("voltage_V"));
        voltage_where = l.For("voltage_V").Where("voltage_V");
      } else {
        PLAN_ASSIGN_OR_RETURN(rate, l.For("rate_rad_per_s").OptionalNumber("rate_rad_per_s"));
        rate_where = l.For("rate_rad_per_s").Where("rate_rad_per_s");
      }
      if (f == "free_stream_m_per_s" && !plan.r_m_m) {
        return NotFoundError(from->Where(form) +
                             ": free-stream speeds need the propellers' radius on the platform, "
                             "[campaign] r_m (v_s = Omega r_m)");
      }
      for (const Reader::Listed& x : list) {
        PlanStep s;
        s.settle_s = settle_s;
        s.measure_s = measure_s;
        s.where = x.where;
        if (f == "rates_rad_per_s") {
          s.rate_rad_per_s = x.value;
          s.rate_where = x.where;
          s.voltage_V = voltage;
          s.voltage_where = voltage_where;
        } else if (f == "voltages_V") {
          s.voltage_V = x.value;
          s.voltage_where = x.where;
          s.rate_rad_per_s = rate.value_or(0.0);
          s.rate_where = rate_where;
        } else {
          if (x.value < 0.0)
            return OutOfRangeError(x.where + fmt::format(": {} m/s is negative", x.value));
          s.rate_rad_per_s = x.value / *plan.r_m_m;
          s.rate_where = x.where + fmt::format(" ({} m/s at r_m = {} m is {:.4g} rad/s)", x.value,
                                               *plan.r_m_m, s.rate_rad_per_s);
          s.voltage_V = voltage;
          s.voltage_where = voltage_where;
        }
        steps->push_back(s);
      }
    }
    for (const PlanStep& s : *steps) {
      if (s.rate_rad_per_s < 0.0) {
        return OutOfRangeError(s.rate_where +
                               fmt::format(": {} rad/s is negative; a campaign turns one way only, "
                                           "rates >= 0 (reverse rotation is not supported)",
                                           s.rate_rad_per_s));
      }
      if (s.voltage_V && *s.voltage_V < 0.0) {
        return OutOfRangeError(s.voltage_where + fmt::format(": {} V is negative", *s.voltage_V));
      }
      if (kind == "wing" && s.voltage_V) {
        return InvalidArgumentError(s.voltage_where + ": a wing run drives no motor; no voltage");
      }
      if (kind == "tare" && s.voltage_V) {
        return InvalidArgumentError(
            s.voltage_where + ": a tare spins the platform without propellers driven; no voltage");
      }
      if (kind == "motor" && s.rate_rad_per_s != 0.0) {
        return InvalidArgumentError(
            s.rate_where + fmt::format(": {} rad/s in a motor sweep; the turntable stays at "
                                       "rest (rate 0)",
                                       s.rate_rad_per_s));
      }
      if (kind == "motor" && !s.voltage_V) {
        return InvalidArgumentError(s.where + ": a motor-sweep step needs a voltage (voltages_V)");
      }
      if (settle.detect && s.settle_s > settle.timeout_s) {
        return OutOfRangeError(
            s.where + fmt::format(": settle_s = {} s is longer than [settle] timeout_s = {} s",
                                  s.settle_s, settle.timeout_s));
      }
    }
    return Status::Ok();
  }

  // What the bench needs for a run, in words, and what changes from the run before.
  static void Prompts(const PlannedRun* prev, PlannedRun* run) {
    if (run->kind == "wing") {
      run->setup =
          fmt::format("mount wing {} and set the pitch jig to {}°", run->wing, Num(run->beta_deg));
      if (prev == nullptr || prev->kind != "wing" || prev->wing != run->wing) {
        run->prompt = run->setup;
      } else if (prev->beta_deg != run->beta_deg) {
        run->prompt =
            fmt::format("set the pitch jig to {}° (wing {})", Num(run->beta_deg), run->wing);
      }
    } else if (run->kind == "tare") {
      run->setup = "remove the propellers: the platform spins alone (tare)";
      if (prev == nullptr || prev->kind != "tare") run->prompt = run->setup;
    } else if (run->kind == "motor") {
      run->setup =
          fmt::format("fit propeller load {} on the motor and aim the tachometer at it", run->load);
      if (prev == nullptr || prev->kind != "motor" || prev->load != run->load)
        run->prompt = run->setup;
    } else if (run->kind == "prop") {
      run->setup = run->wing.empty()
                       ? "fit the propellers on the platform"
                       : fmt::format("fit the propellers ({}) on the platform", run->wing);
      if (prev == nullptr || prev->kind != "prop" || prev->wing != run->wing)
        run->prompt = run->setup;
    } else {
      run->setup = run->wing.empty()
                       ? "mount the robot on the turntable"
                       : fmt::format("mount the robot (wing {} at {}°) on the turntable", run->wing,
                                     Num(run->beta_deg));
      if (prev == nullptr || prev->kind != "hil" || prev->wing != run->wing ||
          prev->beta_deg != run->beta_deg) {
        run->prompt = run->setup;
      }
    }
    run->setup = Capitalized(run->setup);
    run->prompt = Capitalized(run->prompt);
  }

  Status AddRun(PlannedRun run, const std::string& id_where,
                const std::optional<std::string>& prompt) {
    if (!ValidConfigId(run.config)) {
      return InvalidArgumentError(
          id_where + fmt::format(": config id '{}' must be 1–100 letters, digits, '_', '-' or "
                                 "'.' (it names the run's log file)",
                                 run.config));
    }
    auto [it, fresh] = config_where.emplace(run.config, id_where);
    if (!fresh) {
      return InvalidArgumentError(
          id_where + fmt::format(": config '{}' is already planned ({}); each configuration "
                                 "runs once (use repeats for more)",
                                 run.config, it->second));
    }
    run.index = static_cast<int>(plan.runs.size());
    Prompts(plan.runs.empty() ? nullptr : &plan.runs.back(), &run);
    if (prompt) run.prompt = *prompt;
    if (run.PlannedDurationS() > kMaxRunS) {
      return OutOfRangeError(run.where + run.what +
                             fmt::format(": the run lasts {:.3g} s, longer than {} s",
                                         run.PlannedDurationS(), kMaxRunS));
    }
    plan.runs.push_back(std::move(run));
    return Status::Ok();
  }

  Status ParseConfig(const toml::table& t, size_t i, const Reader& defaults) {
    const std::string prefix = fmt::format("configs[{}]", i);
    Reader own(&t, source, prefix);
    SAMARA_RETURN_IF_ERROR(own.CheckKeys({"kind",
                                          "config",
                                          "wing",
                                          "beta_deg",
                                          "load",
                                          "loads",
                                          "propeller",
                                          "prompt",
                                          "rest_s",
                                          "end_rest_s",
                                          "repeats",
                                          "supply_channel",
                                          "current_limit_A",
                                          "settle_s",
                                          "measure_s",
                                          "rates_rad_per_s",
                                          "rate_rad_per_s",
                                          "voltages_V",
                                          "voltage_V",
                                          "free_stream_m_per_s",
                                          "steps"}));
    Layered l{own, defaults};
    std::optional<std::string> s;
    PLAN_ASSIGN_OR_RETURN(s, l.For("kind").OptionalString("kind"));
    if (!s)
      return NotFoundError(own.WhereTable() +
                           ": missing key 'kind' (wing, tare, motor, prop or hil)");
    const std::string kind = *s;
    if (!IsRunKind(kind)) {
      return InvalidArgumentError(
          l.For("kind").Where("kind") +
          fmt::format(": unknown run kind '{}' (wing, tare, motor, prop or hil)", kind));
    }
    PlannedRun base;
    base.kind = kind;
    base.where = At(&t, source);
    base.what = prefix;
    base.settle = settle;
    std::optional<double> v;
    PLAN_ASSIGN_OR_RETURN(v, l.For("rest_s").Bounded("rest_s", 0.0, kMaxPhaseS, false, "s"));
    base.rest_s = v.value_or(5.0);
    PLAN_ASSIGN_OR_RETURN(v,
                          l.For("end_rest_s").Bounded("end_rest_s", 0.0, kMaxPhaseS, false, "s"));
    base.end_rest_s = v.value_or(base.rest_s);
    std::optional<int64_t> n;
    PLAN_ASSIGN_OR_RETURN(n, l.For("repeats").OptionalInt("repeats", 1, 1000));
    base.repeats = static_cast<int>(n.value_or(1));
    PLAN_ASSIGN_OR_RETURN(n, l.For("supply_channel").OptionalInt("supply_channel", 1, 2));
    base.supply_channel = static_cast<int>(n.value_or(1));
    PLAN_ASSIGN_OR_RETURN(
        v, l.For("current_limit_A").Bounded("current_limit_A", 0.0, 1e3, false, "A"));
    base.current_limit_A = v.value_or(0.0);
    SAMARA_RETURN_IF_ERROR(ParseSteps(l, kind, &base.steps));
    std::optional<std::string> prompt;
    PLAN_ASSIGN_OR_RETURN(prompt, own.OptionalString("prompt"));
    std::optional<std::string> config;
    PLAN_ASSIGN_OR_RETURN(config, own.OptionalString("config"));

    auto forbid = [&](std::initializer_list<const char*> keys) -> Status {
      for (const char* k : keys) {
        if (own.Has(k))
          return InvalidArgumentError(own.Where(k) + ": does not apply to a " + kind + " run");
      }
      return Status::Ok();
    };

    if (kind == "wing" || kind == "hil") {
      SAMARA_RETURN_IF_ERROR(forbid({"load", "loads", "propeller"}));
      std::optional<std::string> wing;
      PLAN_ASSIGN_OR_RETURN(wing, own.OptionalString("wing"));
      if (kind == "wing" && !wing)
        return NotFoundError(own.WhereTable() + ": missing key 'wing' (a wing of the geometry)");
      std::vector<Reader::Listed> betas;
      PLAN_ASSIGN_OR_RETURN(betas, own.NumberList("beta_deg", true));
      if (kind == "wing" && betas.empty()) {
        return NotFoundError(own.WhereTable() +
                             ": missing key 'beta_deg' (a pitch or a list of pitches, degrees)");
      }
      if (wing) {
        if (plan.geometry.empty()) {
          return NotFoundError(own.Where("wing") +
                               ": a wing run needs the wing geometry: [campaign] geometry = "
                               "\"W.csv\" (wing,r,chord, the `sysid wing --geometry` format) or "
                               "[geometry.NAME] tables");
        }
        if (plan.geometry.count(*wing) == 0) {
          std::string names;
          for (const auto& [name, w] : plan.geometry) names += (names.empty() ? "" : ", ") + name;
          return NotFoundError(
              own.Where("wing") +
              fmt::format(": wing '{}' is not in the geometry ({}{})", *wing, names,
                          plan.geometry_file.empty() ? "" : " in " + plan.geometry_file));
        }
      }
      if (config && betas.size() > 1) {
        return InvalidArgumentError(own.Where("config") +
                                    ": one config id for several pitches; leave it out (ids "
                                    "are made as WING_bPITCH)");
      }
      std::set<double> seen;
      if (betas.empty())
        betas.push_back({std::numeric_limits<double>::quiet_NaN(), own.WhereTable()});
      for (size_t j = 0; j < betas.size(); ++j) {
        const Reader::Listed& b = betas[j];
        if (std::isfinite(b.value)) {
          if (b.value < 0.0 || b.value > 90.0) {
            return OutOfRangeError(b.where + fmt::format(": pitch {}° outside [0, 90]", b.value));
          }
          if (!seen.insert(b.value).second)
            return InvalidArgumentError(b.where + fmt::format(": pitch {}° twice", b.value));
        }
        PlannedRun run = base;
        run.wing = wing.value_or("");
        run.beta_deg = b.value;
        if (betas.size() > 1) run.what = fmt::format("{} (beta_deg[{}])", prefix, j);
        if (config) {
          run.config = *config;
        } else if (!run.wing.empty() && std::isfinite(run.beta_deg)) {
          run.config = fmt::format("{}_b{}", run.wing, Num(run.beta_deg));
        } else {
          run.config = kind;
        }
        SAMARA_RETURN_IF_ERROR(AddRun(std::move(run), config ? own.Where("config") : b.where,
                                      j == 0 ? prompt : std::nullopt));
      }
      return Status::Ok();
    }

    SAMARA_RETURN_IF_ERROR(forbid({"wing", "beta_deg"}));
    if (kind == "motor") {
      SAMARA_RETURN_IF_ERROR(forbid({"propeller"}));
      std::vector<std::pair<std::string, std::string>> loads;  // name, where
      if (own.Has("load") && own.Has("loads")) {
        return InvalidArgumentError(own.Where("loads") + ": give load or loads, not both");
      }
      if (own.Has("load")) {
        std::optional<std::string> load;
        PLAN_ASSIGN_OR_RETURN(load, own.OptionalString("load"));
        loads.push_back({*load, own.Where("load")});
      } else if (const toml::node* ln = own.Node("loads")) {
        const toml::array* a = ln->as_array();
        if (a == nullptr || a->empty())
          return InvalidArgumentError(own.Where("loads") + ": expected a list of load names");
        for (size_t j = 0; j < a->size(); ++j) {
          auto name = (*a)[j].value_exact<std::string>();
          const std::string where =
              At(&(*a)[j], source) + own.Path("loads") + fmt::format("[{}]", j);
          if (!name || name->empty()) return InvalidArgumentError(where + ": expected a load name");
          loads.push_back({*name, where});
        }
      } else {
        return NotFoundError(own.WhereTable() +
                             ": missing key 'load' (or 'loads'): the propeller the motor drives");
      }
      if (config && loads.size() > 1) {
        return InvalidArgumentError(own.Where("config") +
                                    ": one config id for several loads; leave it out (ids are "
                                    "made as motor_LOAD)");
      }
      for (size_t j = 0; j < loads.size(); ++j) {
        PlannedRun run = base;
        run.load = run.wing = loads[j].first;
        if (loads.size() > 1) run.what = fmt::format("{} (loads[{}])", prefix, j);
        run.config = config.value_or("motor_" + run.load);
        SAMARA_RETURN_IF_ERROR(AddRun(std::move(run),
                                      config ? own.Where("config") : loads[j].second,
                                      j == 0 ? prompt : std::nullopt));
      }
      return Status::Ok();
    }
    SAMARA_RETURN_IF_ERROR(forbid({"load", "loads"}));
    PlannedRun run = base;
    if (kind == "prop") {
      std::optional<std::string> propeller;
      PLAN_ASSIGN_OR_RETURN(propeller, own.OptionalString("propeller"));
      run.wing = propeller.value_or("");
    } else {
      SAMARA_RETURN_IF_ERROR(forbid({"propeller"}));
    }
    if (config) {
      run.config = *config;
    } else {
      int same = 0;
      for (const PlannedRun& r : plan.runs) same += r.kind == kind ? 1 : 0;
      run.config = same == 0 ? kind : fmt::format("{}_{}", kind, same + 1);
    }
    return AddRun(std::move(run), config ? own.Where("config") : own.WhereTable(), prompt);
  }

  Status ParseConfigs() {
    const toml::node* d = root.get("defaults");
    if (d != nullptr && !d->is_table())
      return InvalidArgumentError(At(d, source) + "defaults: expected a table");
    Reader defaults(d != nullptr ? d->as_table() : nullptr, source, "defaults");
    std::vector<std::string_view> known(std::begin(kScheduleKeys), std::end(kScheduleKeys));
    known.push_back("kind");
    static const toml::table kNone;
    const toml::table& defaults_table = d != nullptr ? *d->as_table() : kNone;
    for (const auto& [key, node] : defaults_table) {
      if (std::find(known.begin(), known.end(), key.str()) == known.end()) {
        return InvalidArgumentError(
            At(&node, source) + "defaults." + std::string(key.str()) +
            ": unknown key (defaults hold the schedule keys of [[configs]]: kind, rest_s, "
            "end_rest_s, repeats, supply_channel, current_limit_A, settle_s, measure_s, "
            "rates_rad_per_s, rate_rad_per_s, voltages_V, voltage_V, free_stream_m_per_s)");
      }
    }
    const toml::node* c = root.get("configs");
    if (c == nullptr)
      return NotFoundError(source +
                           ":1:1: no [[configs]]: a plan needs at least one configuration");
    const toml::array* a = c->as_array();
    if (a == nullptr || a->empty())
      return InvalidArgumentError(At(c, source) + "configs: expected [[configs]] tables");
    for (size_t i = 0; i < a->size(); ++i) {
      const toml::table* t = (*a)[i].as_table();
      if (t == nullptr)
        return InvalidArgumentError(At(&(*a)[i], source) +
                                    fmt::format("configs[{}]: expected a table", i));
      SAMARA_RETURN_IF_ERROR(ParseConfig(*t, i, defaults));
    }
    // A load the plan simulates but no run fits is a typo.
    for (const auto& entry : plan.sim_loads) {
      // Not a structured binding: clang 14 cannot capture one in a lambda.
      const std::string& name = entry.first;
      const auto& load = entry.second;
      bool used = std::any_of(plan.runs.begin(), plan.runs.end(),
                              [&](const PlannedRun& r) { return r.load == name; });
      if (!used)
        return InvalidArgumentError(load.where + "sim.loads." + name +
                                    ": no motor run fits load '" + name + "'");
    }
    return Status::Ok();
  }

  // The plan with its geometry inlined, read back to the same runs.
  std::string Resolve() {
    toml::table out = root;
    if (toml::table* c = out["campaign"].as_table()) c->erase("geometry");
    if (!plan.geometry.empty()) {
      toml::table g;
      for (const auto& [name, w] : plan.geometry) {
        toml::array r, chord;
        for (double x : w.r_m) r.push_back(x);
        for (double x : w.chord_m) chord.push_back(x);
        g.insert(name, toml::table{{"r_m", std::move(r)}, {"chord_m", std::move(chord)}});
      }
      out.insert_or_assign("geometry", std::move(g));
    }
    toml::table info;
    info.insert("plan_file", source);
    if (!plan.geometry_file.empty()) info.insert("geometry_file", plan.geometry_file);
    out.insert_or_assign("resolved", std::move(info));
    std::ostringstream ss;
    ss << "# Resolved campaign plan: " << source
       << (plan.geometry_file.empty() ? "" : ", geometry from " + plan.geometry_file)
       << " inlined.\n"
       << toml::toml_formatter(out, toml::toml_formatter::default_flags &
                                        ~toml::format_flags::relaxed_float_precision)
       << "\n";
    return ss.str();
  }
};

}  // namespace

Result<Plan> ParsePlan(std::string_view text, const std::string& source,
                       const std::string& base_dir) {
  Parser p;
  p.source = source;
  p.base_dir = base_dir;
  try {
    p.root = toml::parse(text, source);
  } catch (const toml::parse_error& err) {
    const auto& b = err.source().begin;
    return InvalidArgumentError(
        fmt::format("{}:{}:{}: {}", source, b.line, b.column, err.description()));
  }
  p.plan.source = source;
  p.plan.text = std::string(text);
  for (const auto& [key, node] : p.root) {
    const std::string_view k = key.str();
    if (k != "campaign" && k != "defaults" && k != "settle" && k != "configs" && k != "geometry" &&
        k != "sim" && k != "hil" && k != "resolved") {
      return InvalidArgumentError(
          At(&node, source) + std::string(k) +
          ": unknown key (a plan has [campaign], [defaults], [settle], [[configs]], "
          "[geometry.NAME], [sim.loads.NAME] and [hil])");
    }
  }
  SAMARA_RETURN_IF_ERROR(p.ParseCampaign());
  SAMARA_RETURN_IF_ERROR(p.ParseResolvedInfo());
  SAMARA_RETURN_IF_ERROR(p.ParseSettle());
  SAMARA_RETURN_IF_ERROR(p.ParseSimLoads());
  SAMARA_RETURN_IF_ERROR(p.ParseHil());
  SAMARA_RETURN_IF_ERROR(p.ParseConfigs());
  SAMARA_RETURN_IF_ERROR(p.CheckHil());
  p.plan.resolved_toml = p.Resolve();
  return std::move(p.plan);
}

Result<Plan> LoadPlan(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    return InvalidArgumentError(path + ": is a directory, not a plan");
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFoundError(path + ": cannot open plan file");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) return DataLossError(path + ": read error");
  return ParsePlan(ss.str(), path, std::filesystem::path(path).parent_path().string());
}

std::string PlanFingerprint(const Plan& plan) {
  std::string canon = plan.name + "\n";
  auto num = [](double v) { return fmt::format("{:.17g}", v); };
  for (const PlannedRun& r : plan.runs) {
    canon += fmt::format("run {} {} {} {} {} {} {} {} {} {} {}\n", r.kind, r.config, r.wing,
                         num(r.beta_deg), r.load, num(r.rest_s), num(r.end_rest_s), r.repeats,
                         r.supply_channel, num(r.current_limit_A),
                         r.settle.detect ? num(r.settle.timeout_s) : "fixed");
    for (const PlanStep& s : r.steps) {
      canon +=
          fmt::format(" {} {} {} {}\n", num(s.rate_rad_per_s),
                      s.voltage_V ? num(*s.voltage_V) : "off", num(s.settle_s), num(s.measure_s));
    }
    if (const WingStations* w = plan.Wing(r.wing)) {
      for (size_t i = 0; i < w->r_m.size(); ++i)
        canon += fmt::format(" {} {}", num(w->r_m[i]), num(w->chord_m[i]));
      canon += "\n";
    }
  }
  for (const auto& [name, l] : plan.sim_loads) {
    canon += fmt::format("load {} {} {} {} {} {}\n", name, num(l.c1), num(l.c2), num(l.c3),
                         num(l.kappa_p), num(l.r_p));
  }
  uint64_t h = 1469598103934665603ull;
  for (unsigned char ch : canon) h = (h ^ ch) * 1099511628211ull;
  return fmt::format("{:016x}", h);
}

Status CheckPlanAgainstRig(const Plan& plan, const RigCapabilities& rig) {
  for (const PlannedRun& run : plan.runs) {
    const std::string at = run.where + run.what;
    if (!rig.sim_payload.empty()) {
      const std::string need = run.kind == "wing" ? "wing" : run.kind == "hil" ? "hil" : "prop";
      if (rig.sim_payload != need) {
        return FailedPreconditionError(
            at + fmt::format(": a {} run on {}, whose simulated payload is \"{}\"; a {} "
                             "run needs [sim] payload = \"{}\"",
                             run.kind, rig.source, rig.sim_payload, run.kind, need));
      }
      if (run.kind == "motor" && plan.sim_loads.count(run.load) == 0) {
        return NotFoundError(
            at + fmt::format(": the simulated bench flies propeller load '{}' from [sim.loads.{}] "
                             "(c1, c2, c3, kappa_p, r_p); the plan has none",
                             run.load, run.load));
      }
    }
    if (run.moves() && !rig.turntable) {
      return FailedPreconditionError(at + ": steps set a turntable rate but " + rig.source +
                                     " has no turntable");
    }
    if (run.powers() && !rig.supply) {
      return FailedPreconditionError(at + ": steps set a voltage but " + rig.source +
                                     " has no supply");
    }
    if (run.kind == "motor" && !rig.tachometer) {
      return FailedPreconditionError(
          at + ": a motor sweep measures the motor speed with the tachometer; " + rig.source +
          " has no tachometer device");
    }
    if (run.current_limit_A > rig.max_supply_current_A) {
      return OutOfRangeError(
          at +
          fmt::format(": current_limit_A = {} A exceeds {}'s limits.max_supply_current_A = {} A",
                      run.current_limit_A, rig.source, rig.max_supply_current_A));
    }
    const double current =
        run.current_limit_A > 0.0 ? run.current_limit_A : rig.max_supply_current_A;
    double rate = 0.0;
    for (size_t k = 0; k < run.steps.size(); ++k) {
      const PlanStep& s = run.steps[k];
      if (s.rate_rad_per_s > rig.max_turntable_rate_rad_per_s) {
        return OutOfRangeError(
            s.rate_where +
            fmt::format(": {:.4g} rad/s exceeds {}'s limits.max_turntable_rate_rad_per_s "
                        "= {} rad/s",
                        s.rate_rad_per_s, rig.source, rig.max_turntable_rate_rad_per_s));
      }
      if (s.voltage_V && *s.voltage_V > rig.max_supply_voltage_V) {
        return OutOfRangeError(s.voltage_where +
                               fmt::format(": {} V exceeds {}'s limits.max_supply_voltage_V = {} V",
                                           *s.voltage_V, rig.source, rig.max_supply_voltage_V));
      }
      if (s.voltage_V && *s.voltage_V > 0.0 && current == 0.0) {
        return OutOfRangeError(s.voltage_where +
                               fmt::format(": {} V with a current limit of 0 A ({}'s "
                                           "limits.max_supply_current_A): the supply could deliver "
                                           "no current",
                                           *s.voltage_V, rig.source));
      }
      const double ramp = RampTimeS(rate, s.rate_rad_per_s, rig.max_turntable_accel_rad_per_s2);
      if (s.settle_s < ramp) {
        return OutOfRangeError(
            s.where +
            fmt::format(": settle_s = {} s is shorter than the {:.2f} s ramp from {:.4g} to "
                        "{:.4g} rad/s at {}'s limits.max_turntable_accel_rad_per_s2 = {}",
                        s.settle_s, ramp, rate, s.rate_rad_per_s, rig.source,
                        rig.max_turntable_accel_rad_per_s2));
      }
      rate = s.rate_rad_per_s;
    }
    if (run.repeats > 1 && !run.steps.empty()) {
      const PlanStep& first = run.steps.front();
      const double ramp = RampTimeS(rate, first.rate_rad_per_s, rig.max_turntable_accel_rad_per_s2);
      if (first.settle_s < ramp) {
        return OutOfRangeError(
            first.where +
            fmt::format(": settle_s = {} s is shorter than the {:.2f} s ramp from the "
                        "last step back to the first on a repeat",
                        first.settle_s, ramp));
      }
    }
  }
  return Status::Ok();
}

}  // namespace samara::campaign
