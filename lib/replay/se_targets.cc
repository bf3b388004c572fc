#include "lib/replay/se_targets.h"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "lib/common/file_io.h"

namespace samara::replay {
namespace {

struct Param {
  const char* name;
  // Run kinds of which the plan needs one of `any` and every one of `also`.
  std::vector<std::string> any, also;
};

const std::vector<Param>& Params() {
  static const std::vector<Param> kParams = {
      {"C_L0", {"wing"}, {}},
      {"C_L1", {"wing"}, {}},
      {"C_D0", {"wing"}, {}},
      {"C_D1", {"wing"}, {}},
      {"k_d", {"tare", "prop"}, {}},
      {"k_m", {"motor"}, {}},
      {"R_m", {"motor"}, {}},
      {"c1", {"prop"}, {}},
      {"c2", {"prop"}, {}},
      {"c3", {"prop"}, {"motor"}},
      {"kappa_p", {"prop"}, {"motor"}},
  };
  return kParams;
}

const Param* FindParam(const std::string& name) {
  for (const Param& p : Params())
    if (name == p.name) return &p;
  return nullptr;
}

std::string Known() { return fmt::format("{}", fmt::join(SeTargetNames(), ", ")); }

// One NAME = VALUE entry, checked; `where` prefixes the message.
Status AddTarget(const std::string& where, const std::string& name, double se,
                 std::vector<SeTarget>* out) {
  if (FindParam(name) == nullptr) {
    return InvalidArgumentError(
        fmt::format("{}unknown parameter '{}' (targets name one of {})", where, name, Known()));
  }
  if (!std::isfinite(se) || !(se > 0.0)) {
    return InvalidArgumentError(fmt::format(
        "{}{} = {}: a target standard error must be finite and positive", where, name, se));
  }
  for (const SeTarget& t : *out) {
    if (t.name == name) return InvalidArgumentError(fmt::format("{}{}: given twice", where, name));
  }
  out->push_back({name, se});
  return Status::Ok();
}

Result<std::vector<SeTarget>> ParseList(const std::string& arg) {
  std::vector<SeTarget> out;
  size_t at = 0;
  while (at <= arg.size()) {
    const size_t comma = std::min(arg.find(',', at), arg.size());
    const std::string entry = arg.substr(at, comma - at);
    at = comma + 1;
    const size_t eq = entry.find('=');
    if (eq == std::string::npos || eq == 0) {
      return InvalidArgumentError(fmt::format(
          "'{}': not NAME=SE (e.g. C_L0=5e-5,C_D0=2e-5), nor a file of targets", entry));
    }
    const std::string name = entry.substr(0, eq), value = entry.substr(eq + 1);
    errno = 0;
    char* end = nullptr;
    const double se = std::strtod(value.c_str(), &end);
    if (value.empty() || end != value.c_str() + value.size())
      return InvalidArgumentError(fmt::format("{}: '{}' is not a number", name, value));
    if (errno == ERANGE) {
      return InvalidArgumentError(fmt::format(
          "{}: '{}' is out of range: a target must be finite and positive", name, value));
    }
    SAMARA_RETURN_IF_ERROR(AddTarget("", name, se, &out));
  }
  return out;
}

Result<std::vector<SeTarget>> ParseToml(const std::string& text, const std::string& path) {
  toml::table root;
  try {
    root = toml::parse(text, path);
  } catch (const toml::parse_error& err) {
    const auto& b = err.source().begin;
    return InvalidArgumentError(
        fmt::format("{}:{}:{}: {}", path, b.line, b.column, err.description()));
  }
  std::vector<SeTarget> out;
  for (const auto& [key, node] : root) {
    const auto& b = node.source().begin;
    const std::string where = fmt::format("{}:{}:{}: ", path, b.line, b.column);
    std::optional<double> v = node.value<double>();
    if (!v || !(node.is_floating_point() || node.is_integer())) {
      return InvalidArgumentError(
          fmt::format("{}{}: not a number (a targets file holds NAME = SE lines)", where,
                      std::string(key.str())));
    }
    SAMARA_RETURN_IF_ERROR(AddTarget(where, std::string(key.str()), *v, &out));
  }
  return out;
}

Result<std::vector<SeTarget>> ParseJson(const std::string& text, const std::string& path) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    std::string reason = e.what();
    const auto bracket = reason.find("] ");
    if (bracket != std::string::npos) reason = reason.substr(bracket + 2);
    return InvalidArgumentError(fmt::format("{}: not valid JSON: {}", path, reason));
  }
  if (!j.is_object()) return InvalidArgumentError(path + ": not a JSON object of NAME: SE targets");
  std::vector<SeTarget> out;
  for (const auto& [name, v] : j.items()) {
    if (!v.is_number())
      return InvalidArgumentError(fmt::format("{}: {}: not a number", path, name));
    SAMARA_RETURN_IF_ERROR(AddTarget(path + ": ", name, v.get<double>(), &out));
  }
  return out;
}

std::string Sci(double v) { return fmt::format("{:.2e}", v); }

}  // namespace

const std::vector<std::string>& SeTargetNames() {
  static const std::vector<std::string> kNames = [] {
    std::vector<std::string> n;
    for (const Param& p : Params()) n.push_back(p.name);
    return n;
  }();
  return kNames;
}

Result<std::vector<SeTarget>> ParseSeTargets(const std::string& arg) {
  std::error_code ec;
  Result<std::vector<SeTarget>> out = std::vector<SeTarget>{};
  if (arg.find('=') == std::string::npos && std::filesystem::is_regular_file(arg, ec)) {
    Result<std::string> text = ReadFileToString(arg);
    if (!text.ok()) return text.status();
    out = std::filesystem::path(arg).extension() == ".json" ? ParseJson(*text, arg)
                                                            : ParseToml(*text, arg);
  } else if (arg.find('=') == std::string::npos) {
    return InvalidArgumentError(fmt::format(
        "'{}': neither NAME=SE targets (e.g. C_L0=5e-5,C_D0=2e-5) nor a file of them", arg));
  } else {
    out = ParseList(arg);
  }
  if (out.ok() && out->empty()) return InvalidArgumentError(arg + ": names no target");
  return out;
}

Status CheckSeTargetsReachable(const std::vector<SeTarget>& targets,
                               const std::set<std::string>& run_kinds) {
  for (const SeTarget& t : targets) {
    const Param* p = FindParam(t.name);
    if (p == nullptr) return InvalidArgumentError("unknown parameter '" + t.name + "'");
    bool any = false, also = true;
    for (const std::string& k : p->any) any = any || run_kinds.count(k) > 0;
    for (const std::string& k : p->also) also = also && run_kinds.count(k) > 0;
    if (!any || !also) {
      std::string need = fmt::format("{}", fmt::join(p->any, " or "));
      if (!p->also.empty()) need += fmt::format(" and {}", fmt::join(p->also, " and "));
      return InvalidArgumentError(fmt::format(
          "{}: the plan has no run that identifies it ({} runs needed; it has {})", t.name, need,
          run_kinds.empty() ? "none" : fmt::format("{}", fmt::join(run_kinds, ", "))));
    }
  }
  return Status::Ok();
}

std::vector<SeProgress> CheckSeTargets(const ReplayResult& r,
                                       const std::vector<SeTarget>& targets) {
  auto usable = [](const sysid::Estimate& e) -> std::optional<double> {
    if (std::isfinite(e.se) && e.se > 0.0) return e.se;
    return std::nullopt;
  };
  std::vector<SeProgress> out;
  for (const SeTarget& t : targets) {
    SeProgress p{t, std::nullopt};
    const std::string& n = t.name;
    if (r.wing && r.wing->fit.identification.identified()) {
      const sysid::LiftDragFit& f = r.wing->fit;
      if (n == "C_L0") p.se = usable(f.C_L0);
      if (n == "C_L1") p.se = usable(f.C_L1);
      if (n == "C_D0") p.se = usable(f.C_D0);
      if (n == "C_D1") p.se = usable(f.C_D1);
    }
    if (n == "k_d" && r.tare && r.tare->identification.identified()) p.se = usable(r.tare->k_d);
    if (r.motor && r.motor->identification.identified()) {
      if (n == "k_m") p.se = usable(r.motor->k_m);
      if (n == "R_m") p.se = usable(r.motor->R_m);
    }
    if (r.prop && r.prop->identification().identified()) {
      if (r.prop->with_motor) {
        const sysid::MotorPropellerFit& f = *r.prop->with_motor;
        if (n == "c1") p.se = usable(f.c1);
        if (n == "c2") p.se = usable(f.c2);
        if (n == "c3") p.se = usable(f.c3);
        if (n == "kappa_p") p.se = usable(f.kappa_p);
      } else {
        const sysid::PropellerFit& f = *r.prop->alone;
        if (n == "c1") p.se = usable(f.c1);
        if (n == "c2") p.se = usable(f.c2);
        if (n == "c3" && f.c3) p.se = usable(*f.c3);
        if (n == "kappa_p" && f.kappa_p) p.se = usable(*f.kappa_p);
      }
    }
    out.push_back(p);
  }
  return out;
}

UntilSe::UntilSe(std::vector<SeTarget> targets) : targets_(std::move(targets)) {
  for (const SeTarget& t : targets_) progress_.push_back({t, std::nullopt});
}

void UntilSe::AddRun(const ReplayInput& log, int run, int runs) {
  replay_.Add(log);  // a log that gives nothing is a note of the replay below
  last_run_ = run;
  runs_ = runs;
  ++runs_checked_;
  Result<ReplayResult> r = replay_.Identify();
  if (r.ok()) {
    progress_ = CheckSeTargets(*r, targets_);
    why_not_.clear();
  } else {
    for (SeProgress& p : progress_) p.se.reset();
    why_not_ = r.status().message();
  }
  history_.emplace_back(run, progress_);
}

bool UntilSe::all_reached() const {
  return std::all_of(progress_.begin(), progress_.end(),
                     [](const SeProgress& p) { return p.reached(); });
}

bool UntilSe::any_unidentified() const {
  return std::any_of(progress_.begin(), progress_.end(),
                     [](const SeProgress& p) { return !p.se.has_value(); });
}

std::string UntilSe::ProgressLine() const {
  std::string line = fmt::format("until-se after run {} of {}:", last_run_, runs_);
  const char* sep = " ";
  for (const SeProgress& p : progress_) {
    if (!p.se) {
      line +=
          fmt::format("{}{} not identified yet (target {})", sep, p.target.name, Sci(p.target.se));
    } else {
      line += fmt::format("{}{} {} {} {}{}", sep, p.target.name, Sci(*p.se),
                          p.reached() ? "≤" : ">", Sci(p.target.se), p.reached() ? " reached" : "");
    }
    sep = "; ";
  }
  if (all_reached()) line += " — every target reached";
  return line;
}

std::string UntilSe::StopReason() const {
  return fmt::format("until-se: every target standard error reached after run {} of {}", last_run_,
                     runs_);
}

std::string UntilSe::NotReached() const {
  std::string out;
  for (const SeProgress& p : progress_) {
    if (p.reached()) continue;
    out += out.empty() ? "" : ", ";
    out += p.se ? fmt::format("{} ({} > {})", p.target.name, Sci(*p.se), Sci(p.target.se))
                : fmt::format("{} (not identified; target {})", p.target.name, Sci(p.target.se));
  }
  return out;
}

nlohmann::json UntilSe::Json() const {
  auto ses = [](const std::vector<SeProgress>& progress) {
    nlohmann::json se = nlohmann::json::object();
    for (const SeProgress& p : progress)
      se[p.target.name] = p.se ? nlohmann::json(*p.se) : nlohmann::json(nullptr);
    return se;
  };
  nlohmann::json targets = nlohmann::json::object(), se = ses(progress_);
  nlohmann::json reached = nlohmann::json::array(), not_reached = nlohmann::json::array();
  for (const SeProgress& p : progress_) {
    targets[p.target.name] = p.target.se;
    (p.reached() ? reached : not_reached).push_back(p.target.name);
  }
  nlohmann::json history = nlohmann::json::array();
  for (const auto& [run, progress] : history_)
    history.push_back({{"run", run}, {"se", ses(progress)}});
  nlohmann::json j{{"targets", targets},
                   {"se", se},
                   {"reached", reached},
                   {"not_reached", not_reached},
                   {"all_reached", all_reached()},
                   {"checked_after_run", last_run_},
                   {"runs_checked", runs_checked_},
                   {"history", history}};
  if (!why_not_.empty()) j["not_identified_because"] = why_not_;
  return j;
}

}  // namespace samara::replay
