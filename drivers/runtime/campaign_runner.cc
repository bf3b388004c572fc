#include "drivers/runtime/campaign_runner.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <set>
#include <thread>

#include "drivers/interfaces/devices.h"
#include "drivers/runtime/log_recorder.h"
#include "drivers/runtime/settle_judge.h"
#include "lcmtypes/channels.h"
#include "lib/campaign/log_name.h"
#include "lib/common/file_io.h"
#include "samara/session_info_t.hpp"

namespace samara::runtime {

namespace fs = std::filesystem;
using campaign::PlannedRun;

namespace {

double SteadyS() {
  using namespace std::chrono;
  return duration_cast<duration<double>>(steady_clock::now().time_since_epoch()).count();
}

nlohmann::json NumberOrNull(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

nlohmann::json ToJson(const RunRecord& r) {
  return nlohmann::json{{"config", r.config},
                        {"wing", r.wing},
                        {"beta_deg", NumberOrNull(r.beta_deg)},
                        {"kind", r.kind},
                        {"log", r.log},
                        {"messages", r.messages},
                        {"lost", r.lost},
                        {"index", r.index},
                        {"attempt", r.attempt},
                        {"status", r.status},
                        {"rig_time_s", r.rig_time_s},
                        {"wall_time_s", r.wall_time_s},
                        {"start_utime", r.start_utime},
                        {"end_utime", r.end_utime},
                        {"steps_planned", r.steps_planned},
                        {"steps_complete", r.steps_complete},
                        {"steps_unsettled", r.steps_unsettled},
                        {"seed", r.seed},
                        {"end_reason", r.end_reason},
                        {"faults", r.faults}};
}

// campaign.json written by an earlier invocation, for --resume.
Result<RunRecord> RecordFromJson(const nlohmann::json& j, const std::string& where) {
  RunRecord r;
  try {
    r.config = j.at("config").get<std::string>();
    r.wing = j.value("wing", "");
    r.beta_deg = j.contains("beta_deg") && j["beta_deg"].is_number()
                     ? j["beta_deg"].get<double>()
                     : std::numeric_limits<double>::quiet_NaN();
    r.kind = j.at("kind").get<std::string>();
    r.log = j.at("log").get<std::string>();
    if (Status name = campaign::CheckCampaignLogName(r.log); !name.ok()) {
      return InvalidArgumentError(where + ": " + name.message());
    }
    r.messages = j.value("messages", uint64_t{0});
    r.lost = j.value("lost", uint64_t{0});
    r.index = j.at("index").get<int>();
    r.attempt = j.value("attempt", 1);
    r.status = j.at("status").get<std::string>();
    r.rig_time_s = j.value("rig_time_s", 0.0);
    r.wall_time_s = j.value("wall_time_s", 0.0);
    r.start_utime = j.value("start_utime", int64_t{0});
    r.end_utime = j.value("end_utime", int64_t{0});
    r.steps_planned = j.value("steps_planned", 0);
    r.steps_complete = j.value("steps_complete", 0);
    r.steps_unsettled = j.value("steps_unsettled", 0);
    r.seed = j.value("seed", uint64_t{0});
    r.end_reason = j.value("end_reason", "");
    if (j.contains("faults")) r.faults = j["faults"].get<std::vector<std::string>>();
  } catch (const nlohmann::json::exception& e) {
    return InvalidArgumentError(where + ": " + e.what());
  }
  return r;
}

// Run markers' planned length of a run: the schedule plus the spin-down.
double PlannedRunS(const PlannedRun& run, double accel) {
  const double last = run.steps.empty() ? 0.0 : run.steps.back().rate_rad_per_s;
  const double spin_down =
      accel > 0.0 && last != 0.0 ? std::abs(last) / accel + kSpinDownMarginS : 0.0;
  return run.PlannedDurationS() + spin_down;
}

}  // namespace

campaign::RigCapabilities CapabilitiesOf(const RigFile& rig) {
  campaign::RigCapabilities c;
  c.source = rig.source;
  c.max_turntable_rate_rad_per_s = rig.limits.max_turntable_rate_rad_per_s;
  c.max_turntable_accel_rad_per_s2 = rig.limits.max_turntable_accel_rad_per_s2;
  c.max_supply_voltage_V = rig.limits.max_supply_voltage_V;
  c.max_supply_current_A = rig.limits.max_supply_current_A;
  c.turntable = rig.Find(DeviceKind::kTurntable) != nullptr;
  c.supply = rig.Find(DeviceKind::kSupply) != nullptr;
  c.power = rig.Find(DeviceKind::kPower) != nullptr;
  c.tachometer = rig.Find(DeviceKind::kTachometer) != nullptr;
  if (rig.sim) c.sim_payload = sim::PayloadName(rig.sim->payload);
  return c;
}

struct CampaignRunner::Impl : RuntimeObserver {
  CampaignRunner* self = nullptr;
  BackendRegistry registry;
  CampaignOptions options;
  std::unique_ptr<bus::LcmBus> bus;
  SessionSettings session;
  std::string fingerprint;
  std::vector<double> planned_s;  // per run, with the spin-down
  std::set<int> complete;         // run indices recorded complete by an earlier invocation
  double previous_wall_s = 0.0;   // earlier invocations
  double previous_rig_s = 0.0;
  std::string settle_note;

  // Progress of the run going on.
  CampaignConsole* console = nullptr;
  CampaignProgress progress;
  double start_wall_s = 0.0;  // this invocation
  double run_start_wall_s = 0.0;
  double wall_in_runs_s = 0.0;  // this invocation's completed runs
  double rig_in_runs_s = 0.0;
  double later_planned_s = 0.0;  // planned time of the runs after this one

  bool reproducible() const { return options.url.empty() && self->rig_.sim.has_value(); }

  void Fill(const LiveReadings& live) {
    progress.live = live;
    const double now = SteadyS();
    progress.elapsed_wall_s = now - start_wall_s;
    const double run_rig_s = live.t_us * 1e-6;
    progress.elapsed_rig_s = rig_in_runs_s + run_rig_s;
    const double this_run = planned_s[progress.planned->index];
    progress.remaining_rig_s = std::max(0.0, this_run - run_rig_s) + later_planned_s;
    const double wall_runs = wall_in_runs_s + (now - run_start_wall_s);
    const double rig_runs = rig_in_runs_s + run_rig_s;
    if (rig_runs > 1.0 && wall_runs > 0.2) {
      progress.eta_wall_s = progress.remaining_rig_s * wall_runs / rig_runs;
    } else {
      const double scale =
          self->rig_.sim ? options.time_scale.value_or(self->rig_.sim->time_scale) : 1.0;
      progress.eta_wall_s = scale > 0.0 ? progress.remaining_rig_s / scale : -1.0;
    }
  }
  void OnMarker(const samara::run_marker_t& marker) override {
    if (console == nullptr) return;
    console->OnMarker(progress, marker);
  }
  void OnTick(const LiveReadings& live) override {
    if (console == nullptr) return;
    Fill(live);
    console->OnTick(progress);
  }

  std::string LogName(const PlannedRun& run) const {
    const std::string base = fmt::format("{:03d}_{}", run.index + 1, run.config);
    if (options.force) return base + ".lcm";
    std::error_code ec;
    if (!fs::exists(fs::path(options.out_dir) / (base + ".lcm"), ec)) return base + ".lcm";
    for (int k = 1;; ++k) {
      const std::string name = fmt::format("{}.retry{}.lcm", base, k);
      if (!fs::exists(fs::path(options.out_dir) / name, ec)) return name;
    }
  }

  Status WriteJson() const {
    const std::string path = (fs::path(options.out_dir) / kCampaignJson).string();
    // The file is replaced by rename (its temporary made with O_EXCL); a
    // link planted in its place would have the link's target replaced.
    std::error_code ec;
    if (fs::is_symlink(fs::symlink_status(path, ec))) {
      return InvalidArgumentError(path +
                                  ": is a symbolic link; campaign.json is never written through "
                                  "one (remove it)");
    }
    return WriteFileAtomically(path, self->CampaignJson() + "\n");
  }
};

CampaignRunner::CampaignRunner() : impl_(std::make_unique<Impl>()) {}
CampaignRunner::~CampaignRunner() = default;

Result<RigFile> CampaignRunner::RigForRun(const PlannedRun& run) const {
  RigFile r = rig_;
  Experiment e;
  e.kind = run.kind;
  e.config = run.config;
  e.wing = run.wing;
  e.beta_deg = run.beta_deg;
  e.rest_s = run.rest_s;
  e.end_rest_s = run.end_rest_s;
  e.repeats = run.repeats;
  e.supply_channel = run.supply_channel;
  e.supply_channel_where = run.where + run.what + ".supply_channel: ";
  e.current_limit_A =
      run.current_limit_A > 0.0 ? run.current_limit_A : rig_.limits.max_supply_current_A;
  for (const campaign::PlanStep& s : run.steps) {
    e.steps.push_back({s.rate_rad_per_s, s.voltage_V, s.settle_s, s.measure_s, s.where + ": "});
  }
  e.settle.detect = run.settle.detect && SettleDetectionAvailable();
  e.settle.timeout_s = run.settle.timeout_s;
  e.settle.rate_tolerance_rad_per_s = run.settle.rate_tolerance_rad_per_s;
  e.settle.rate_tolerance_fraction = run.settle.rate_tolerance_fraction;
  e.settle.load_window_s = run.settle.load_window_s;
  e.settle.load_drift_fraction = run.settle.load_drift_fraction;
  e.settle.load_drift_sigmas = run.settle.load_drift_sigmas;
  r.experiment = std::move(e);
  if (r.sim) {
    sim::SimParams& p = *r.sim;
    p.seed = sim::RunSeed(rig_.sim->seed, run.config);
    if (!run.wing.empty() && (run.kind == "wing" || run.kind == "hil")) {
      const campaign::WingStations* w = plan_.Wing(run.wing);
      if (w == nullptr)
        return NotFoundError(run.where + run.what + ": wing '" + run.wing + "' has no geometry");
      p.wing_name = w->wing;
      p.wing_r_m = w->r_m;
      p.wing_chord_m = w->chord_m;
      if (std::isfinite(run.beta_deg)) p.beta_rad = run.beta_deg * std::numbers::pi / 180.0;
    }
    if (run.kind == "motor") {
      auto it = plan_.sim_loads.find(run.load);
      if (it == plan_.sim_loads.end()) {
        return NotFoundError(run.where + run.what + ": no [sim.loads." + run.load +
                             "] for the simulated bench");
      }
      p.c1 = it->second.c1;
      p.c2 = it->second.c2;
      p.c3 = it->second.c3;
      p.kappa_p = it->second.kappa_p;
      p.r_p_m = it->second.r_p;
    }
  }
  return r;
}

Result<std::unique_ptr<CampaignRunner>> CampaignRunner::Create(campaign::Plan plan, RigFile rig,
                                                               const BackendRegistry& registry,
                                                               CampaignOptions options) {
  std::unique_ptr<CampaignRunner> c(new CampaignRunner());
  c->plan_ = std::move(plan);
  c->rig_ = std::move(rig);
  Impl& m = *c->impl_;
  m.self = c.get();
  m.registry = registry;
  m.options = options;
  if (options.out_dir.empty()) return InvalidArgumentError("no output folder (--out DIR)");
  if (options.resume && options.force)
    return InvalidArgumentError("--resume continues a campaign, --force replaces it: give one");
  if (options.time_scale && !c->rig_.sim && *options.time_scale != 1.0) {
    return InvalidArgumentError("--time-scale applies to sim:// rigs only; " + c->rig_.source +
                                " drives real devices");
  }
  SAMARA_RETURN_IF_ERROR(campaign::CheckPlanAgainstRig(c->plan_, CapabilitiesOf(c->rig_)));
  SAMARA_RETURN_IF_ERROR(CheckExternalControl(c->rig_, options.external_control));

  // Every run's schedule and simulated configuration, built (nothing is
  // configured or moved) so that a problem in the last run is found
  // before the first one moves.
  bus::LcmBus dry("memq://");
  if (!dry.ok()) return dry.status();
  for (const PlannedRun& run : c->plan_.runs) {
    Result<RigFile> r = c->RigForRun(run);
    if (!r.ok()) return r.status();
    RuntimeOptions ro;
    ro.time_scale = options.time_scale;
    ro.publish_on_bus = false;
    ro.external_control = options.external_control;  // the key file is checked here too
    ro.allow_odrive_watchdog_off = options.allow_odrive_watchdog_off;
    Result<std::unique_ptr<Runtime>> rt = Runtime::Create(std::move(*r), registry, &dry, ro);
    if (!rt.ok())
      return Status(rt.status().code(),
                    run.where + run.what + " (" + run.config + "): " + rt.status().message());
    m.planned_s.push_back(PlannedRunS(run, c->rig_.limits.max_turntable_accel_rad_per_s2));
  }
  {
    RigFile probe = c->rig_;
    Experiment e;
    e.settle.detect = std::any_of(c->plan_.runs.begin(), c->plan_.runs.end(),
                                  [](const PlannedRun& r) { return r.settle.detect; });
    (void)MakeSettleJudge(e, probe, &m.settle_note);
  }

  m.fingerprint = campaign::PlanFingerprint(c->plan_);
  CampaignSummary& sum = c->summary_;
  sum.planned_runs = static_cast<int>(c->plan_.runs.size());
  const fs::path dir(options.out_dir);
  const fs::path json_path = dir / kCampaignJson;
  std::error_code ec;
  const bool dir_exists = fs::exists(dir, ec);
  if (dir_exists && !fs::is_directory(dir, ec))
    return InvalidArgumentError(options.out_dir + ": exists and is not a folder");
  bool has_logs = false;
  if (dir_exists) {
    for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
      has_logs = has_logs || e.path().extension() == ".lcm";
    }
  }
  const bool has_json = dir_exists && fs::exists(json_path, ec);
  if (options.resume) {
    if (!has_json) {
      return NotFoundError(fmt::format("{}: no {} to resume (start the campaign without --resume)",
                                       options.out_dir, kCampaignJson));
    }
    Result<std::string> text = ReadFileToString(json_path.string());
    if (!text.ok()) return text.status();
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(*text);
    } catch (const nlohmann::json::parse_error& e) {
      return InvalidArgumentError(
          fmt::format("{}: byte {}: {}", json_path.string(), e.byte, e.what()));
    }
    const nlohmann::json camp = j.value("campaign", nlohmann::json::object());
    const std::string fp = camp.value("plan_fingerprint", "");
    if (fp != m.fingerprint) {
      return FailedPreconditionError(
          fmt::format("{}: holds campaign '{}' of another plan (plan fingerprint {}, {} has {}); "
                      "resume it with the plan it was "
                      "started with, or start afresh in another folder",
                      json_path.string(), camp.value("name", "?"), fp.empty() ? "none" : fp,
                      c->plan_.source, m.fingerprint));
    }
    m.session.session_id = camp.value("session_id", int64_t{0});
    m.previous_wall_s = j.value("wall_time_s", 0.0);
    m.previous_rig_s = j.value("rig_time_s", 0.0);
    if (!j.contains("runs") || !j["runs"].is_array())
      return InvalidArgumentError(json_path.string() + ": no runs list");
    for (size_t i = 0; i < j["runs"].size(); ++i) {
      Result<RunRecord> r =
          RecordFromJson(j["runs"][i], fmt::format("{}: runs[{}]", json_path.string(), i));
      if (!r.ok()) return r.status();
      // A run recorded as running was cut off (the process was killed).
      if (r->status == "running") r->status = "aborted";
      sum.runs.push_back(*r);
    }
    for (const RunRecord& r : sum.runs) {
      if (r.status == "complete" && fs::exists(dir / r.log, ec) && r.index >= 0 &&
          r.index < static_cast<int>(c->plan_.runs.size()) &&
          c->plan_.runs[r.index].config == r.config) {
        m.complete.insert(r.index);
      }
    }
  } else if ((has_json || has_logs) && !options.force) {
    return FailedPreconditionError(
        fmt::format("{}: holds {} already; pass --resume to continue that campaign, or --force to "
                    "start afresh (its logs are "
                    "replaced atomically, run by run)",
                    options.out_dir, has_json ? "a campaign (campaign.json)" : "event logs"));
  }
  if (!dir_exists) {
    // Created when the campaign starts; here only checked that it can be.
    fs::path parent = fs::absolute(dir, ec).parent_path();
    while (!parent.empty() && !fs::exists(parent, ec) && parent != parent.parent_path())
      parent = parent.parent_path();
    if (!fs::is_directory(parent, ec)) {
      return InvalidArgumentError(fmt::format("{}: cannot create the folder ({} is not a folder)",
                                              options.out_dir, parent.string()));
    }
  }
  // One session for every run of the campaign (and of its resumptions).
  m.session.plan_file_name = c->plan_.source;
  m.session.plan_toml = c->plan_.resolved_toml;
  m.session.reproducible = m.reproducible();
  if (m.session.session_id == 0) {
    m.session.session_id =
        m.session.reproducible
            ? static_cast<int64_t>(sim::RunSeed(c->rig_.sim->seed, "session " + m.fingerprint) | 1u)
            : NewSessionId();
  }
  sum.session_id = m.session.session_id;
  sum.skipped_runs = static_cast<int>(m.complete.size());
  return c;
}

std::vector<CampaignRunner::Pending> CampaignRunner::PendingRuns() const {
  std::vector<Pending> out;
  bool first = true;
  for (const PlannedRun& run : plan_.runs) {
    if (impl_->complete.count(run.index) > 0) continue;
    // After a resume the bench's state is unknown: the first run asks for
    // its whole set-up.
    const bool resumed = !impl_->complete.empty() || !summary_.runs.empty();
    out.push_back({&run, first && resumed ? run.setup : run.prompt});
    first = false;
  }
  return out;
}

std::string CampaignRunner::CampaignJson() const {
  const Impl& m = *impl_;
  nlohmann::json runs = nlohmann::json::array();
  for (const RunRecord& r : summary_.runs) runs.push_back(ToJson(r));
  nlohmann::json camp{{"name", plan_.name},
                      {"plan_file", plan_.source},
                      {"plan_fingerprint", m.fingerprint},
                      {"rig_name", rig_.name},
                      {"rig_file", rig_.source},
                      {"session_id", summary_.session_id},
                      {"session_id_hex", fmt::format("{:016x}", summary_.session_id)},
                      {"software_version", SoftwareVersion()},
                      {"planned_runs", summary_.planned_runs},
                      {"simulated", rig_.sim.has_value()},
                      {"reproducible", m.session.reproducible},
                      {"url", m.options.url}};
  if (rig_.sim) camp["seed"] = rig_.sim->seed;
  if (!m.settle_note.empty()) camp["settle_note"] = m.settle_note;
  nlohmann::json j{{"status", summary_.status},
                   {"in_progress", summary_.in_progress},
                   {"rig_time_s", summary_.rig_time_s},
                   {"wall_time_s", summary_.wall_time_s},
                   {"runs", runs},
                   {"campaign", camp},
                   {"message", summary_.message},
                   {"faults", summary_.faults}};
  if (!summary_.stop_reason.empty()) {
    j["stop_reason"] = summary_.stop_reason;
    j["runs_not_started"] = summary_.runs_not_started;
  }
  for (const auto& [key, text] : extra_json) {
    nlohmann::json v = nlohmann::json::parse(text, nullptr, false);
    if (!v.is_discarded() && !j.contains(key)) j[key] = std::move(v);
  }
  return j.dump(2);
}

namespace {

// Keeps the session announced on its URL while the campaign waits for the
// operator, so that no other rig claims the URL between two runs.
class PromptHeartbeat {
 public:
  PromptHeartbeat(bus::LcmBus* bus, samara::session_info_t msg) : bus_(bus), msg_(std::move(msg)) {
    if (bus_ == nullptr) return;
    thread_ = std::thread([this] {
      while (!done_) {
        msg_.utime = drivers::HostUtimeNow();
        (void)bus_->Publish(channels::kSession, msg_);
        for (int i = 0; i < 10 && !done_; ++i)
          std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
    });
  }
  ~PromptHeartbeat() {
    done_ = true;
    if (thread_.joinable()) thread_.join();
  }

 private:
  bus::LcmBus* bus_;
  samara::session_info_t msg_;
  std::atomic<bool> done_{false};
  std::thread thread_;
};

}  // namespace

Status CampaignRunner::Run(CampaignConsole* console, const std::atomic<bool>* stop_requested,
                           const std::atomic<int>* stop_signal) {
  Impl& m = *impl_;
  CampaignSummary& sum = summary_;
  auto stop_asked = [&] { return stop_requested != nullptr && stop_requested->load(); };
  m.console = console;
  m.start_wall_s = SteadyS();
  sum.rig_time_s = m.previous_rig_s;
  sum.wall_time_s = m.previous_wall_s;
  sum.in_progress = true;
  sum.status = "aborted";  // what an interrupted campaign.json says

  // In-process only: an LCM instance nobody else can reach, never
  // published on. With a URL: claimed once for the whole campaign.
  m.bus = std::make_unique<bus::LcmBus>(m.options.url.empty() ? "memq://" : m.options.url);
  if (!m.bus->ok()) return m.bus->status();
  if (!m.options.url.empty()) {
    PresenceOptions p;
    p.window_s = m.options.presence_window_s;
    p.own_session_id = m.session.session_id;
    p.stop_requested = stop_requested;
    Status free = CheckUrlIsFree(m.bus.get(), p);
    if (!free.ok() && free.code() == StatusCode::kFailedPrecondition &&
        m.options.allow_shared_url) {
      if (m.options.log != nullptr) {
        std::fprintf(m.options.log,
                     "samara %s: sharing the URL as asked (--allow-shared-url): %s\n",
                     m.options.command.c_str(), free.message().c_str());
      }
      free = Status::Ok();
    }
    if (!free.ok()) return free;
  }
  std::error_code ec;
  fs::create_directories(m.options.out_dir, ec);
  if (ec)
    return InvalidArgumentError(
        fmt::format("{}: cannot create the folder: {}", m.options.out_dir, ec.message()));
  SAMARA_RETURN_IF_ERROR(m.WriteJson());

  const std::vector<Pending> pending = PendingRuns();
  const int n = static_cast<int>(plan_.runs.size());
  std::string status = "complete";
  std::string message;
  auto finish = [&](const std::string& s, const std::string& why) {
    status = s;
    message = why;
  };
  for (size_t k = 0; k < pending.size(); ++k) {
    const PlannedRun& run = *pending[k].run;
    // Reproducible runs start where the runs before them in the plan ended.
    int64_t epoch_utime = sim::kReproducibleEpochUtime;
    for (const RunRecord& r : sum.runs) {
      if (r.status == "complete" && r.index < run.index)
        epoch_utime = std::max(epoch_utime, r.end_utime);
    }
    m.later_planned_s = 0.0;
    for (size_t j = k + 1; j < pending.size(); ++j)
      m.later_planned_s += m.planned_s[pending[j].run->index];
    m.progress = CampaignProgress{};
    m.progress.run = run.index + 1;
    m.progress.runs = n;
    m.progress.planned = &run;

    if (stop_asked()) {
      sum.stop_signal = stop_signal != nullptr ? stop_signal->load() : 0;
      finish("aborted",
             fmt::format("stopped before run {} of {} ({})", run.index + 1, n, run.config));
      break;
    }
    if (!pending[k].prompt.empty() && console != nullptr) {
      std::unique_ptr<PromptHeartbeat> beat;
      if (!m.options.url.empty()) {
        beat = std::make_unique<PromptHeartbeat>(
            m.bus.get(),
            MakeSessionInfo(m.session, m.options.command, rig_.name, rig_.source, rig_.text));
      }
      const bool go = console->Prompt(run, pending[k].prompt, run.index + 1, n, stop_requested);
      if (!go || stop_asked()) {
        sum.stop_signal = stop_asked() && stop_signal != nullptr ? stop_signal->load() : 0;
        sum.stopped_at_prompt = !stop_asked();
        finish("aborted", fmt::format("stopped at the prompt before run {} of {} ({})",
                                      run.index + 1, n, run.config));
        break;
      }
    }

    RunRecord rec;
    rec.index = run.index;
    for (const RunRecord& r : sum.runs) {
      if (r.index == run.index) rec.attempt = std::max(rec.attempt, r.attempt + 1);
    }
    rec.config = run.config;
    rec.wing = run.wing;
    rec.kind = run.kind;
    rec.beta_deg = run.beta_deg;
    rec.log = m.LogName(run);
    rec.status = "running";
    rec.steps_planned = static_cast<int>(run.steps.size()) * run.repeats;
    Result<RigFile> run_rig = RigForRun(run);
    if (!run_rig.ok()) return run_rig.status();  // validated in Create
    if (run_rig->sim) rec.seed = run_rig->sim->seed;

    LogRecorderOptions lo;
    lo.path = (fs::path(m.options.out_dir) / rec.log).string();
    lo.replace = m.options.force;
    lo.block_when_full = rig_.sim.has_value();
    lo.max_queue_bytes = m.options.recorder_queue_bytes;
    Result<std::unique_ptr<LogRecorder>> recorder = LogRecorder::Open(lo);
    if (!recorder.ok()) {
      rec.status = "fault";
      rec.faults.push_back(recorder.status().message());
      sum.runs.push_back(rec);
      sum.faults.push_back(recorder.status().message());
      finish("fault", fmt::format("run {} ({}): cannot record: {}", run.index + 1, run.config,
                                  recorder.status().message()));
      break;
    }
    sum.runs.push_back(rec);
    SAMARA_RETURN_IF_ERROR(m.WriteJson());

    RuntimeOptions ro;
    ro.time_scale = m.options.time_scale;
    ro.log = m.options.log;
    ro.log_phases = false;  // the console shows the progress
    ro.command = m.options.command;
    ro.allow_odrive_watchdog_off = m.options.allow_odrive_watchdog_off;
    ro.sinks = {recorder->get()};
    ro.sinks.insert(ro.sinks.end(), m.options.sinks.begin(), m.options.sinks.end());
    ro.publish_on_bus = !m.options.url.empty();
    ro.session = m.session;
    if (m.session.reproducible) ro.sim_epoch_utime = epoch_utime;
    ro.url_claimed = true;
    ro.observer = &m;
    ro.external_control = m.options.external_control;
    ro.settle_judge = [judged = *run_rig->experiment, rig = *run_rig] {
      return MakeSettleJudge(judged, rig, nullptr);
    };
    if (console != nullptr) {
      m.Fill(LiveReadings{});
      console->OnRunStart(m.progress);
    }
    m.run_start_wall_s = SteadyS();
    Result<std::unique_ptr<Runtime>> rt =
        Runtime::Create(std::move(*run_rig), m.registry, m.bus.get(), ro);
    Status ran = rt.ok() ? (*rt)->Run(stop_requested, stop_signal) : rt.status();
    // A run refused, or whose devices never started, moved nothing: it
    // never replaces an earlier log under --force.
    Status closed = (*recorder)->Close(/*replace_earlier=*/ran.ok());
    RunRecord& r = sum.runs.back();
    r.messages = (*recorder)->messages();
    r.lost = (*recorder)->lost();
    r.wall_time_s = SteadyS() - m.run_start_wall_s;
    if (rt.ok()) {
      const RuntimeSummary& s = (*rt)->summary();
      r.rig_time_s = s.runtime_s;
      r.start_utime = s.start_utime;
      r.end_utime = s.end_utime;
      r.steps_complete = s.steps_complete;
      r.steps_unsettled = s.steps_unsettled;
      r.faults = s.faults;
      r.end_reason = EndReasonName(s.end_reason);
      if (ran.ok() && !s.safe_state_confirmed) {
        sum.safe_state_confirmed = false;
        sum.unconfirmed.insert(sum.unconfirmed.end(), s.unconfirmed.begin(), s.unconfirmed.end());
        r.faults.insert(r.faults.end(), s.unconfirmed.begin(), s.unconfirmed.end());
      }
      if (!ran.ok() && s.preflight_refused) {
        r.status = "refused";
        r.faults.push_back(ran.message());
        sum.preflight_refused = true;
      } else if (!ran.ok()) {
        r.status = "fault";
        r.faults.push_back(ran.message());
      } else if (s.end_reason == EndReason::kCompleted && s.safe_state_confirmed && s.faults.empty()) {
        r.status = "complete";
      } else if (s.end_reason == EndReason::kStopRequested) {
        r.status = "aborted";
        sum.stop_signal = s.stop_signal;
      } else {
        r.status = "fault";
      }
    } else {
      r.status = "fault";
      r.faults.push_back(rt.status().message());
    }
    if (!closed.ok()) {
      r.status = "fault";
      r.faults.push_back("log: " + closed.message());
    }
    if (r.status == "aborted" && r.messages == 0) {
      // Stopped before the devices started: nothing ran, nothing to keep;
      // an earlier log that --force was to replace stays.
      std::error_code rm;
      if ((*recorder)->holds_log()) fs::remove(fs::path(m.options.out_dir) / r.log, rm);
      sum.runs.pop_back();
      sum.stop_signal = stop_signal != nullptr ? stop_signal->load() : 0;
      finish("aborted",
             fmt::format("stopped before run {} of {} ({}) started", run.index + 1, n, run.config));
      break;
    }
    m.wall_in_runs_s += r.wall_time_s;
    m.rig_in_runs_s += r.rig_time_s;
    sum.rig_time_s += r.rig_time_s;
    sum.wall_time_s = m.previous_wall_s + (SteadyS() - m.start_wall_s);
    for (const std::string& f : r.faults)
      sum.faults.push_back(fmt::format("run {} ({}): {}", run.index + 1, run.config, f));
    SAMARA_RETURN_IF_ERROR(m.WriteJson());
    if (console != nullptr) console->OnRunEnd(r);
    if (r.status == "complete") {
      // The hooks may reallocate sum.runs no more than they may run the rig:
      // r is copied for them.
      const RunRecord done = r;
      if (on_run_complete) on_run_complete(done);
      std::optional<std::string> stop;
      if (stop_after_run && k + 1 < pending.size()) stop = stop_after_run(done);
      if (!extra_json.empty() || stop) SAMARA_RETURN_IF_ERROR(m.WriteJson());
      if (stop) {
        const int left = static_cast<int>(pending.size() - (k + 1));
        sum.stop_reason = *stop;
        sum.runs_not_started = left;
        finish("complete", fmt::format("{}; {} of {} runs not started", *stop, left, n));
        break;
      }
      continue;
    }
    // A run whose devices never started was never confirmed: nothing moved.
    const char* safe = !ran.ok()                    ? "nothing was moved"
                       : sum.safe_state_confirmed ? "the rig was left safe"
                                                  : "the rig could NOT be confirmed safe";
    if (r.status == "aborted") {
      finish("aborted",
             fmt::format("stopped in run {} of {} ({}), {} of {} steps complete; {}", run.index + 1, n,
                         run.config, r.steps_complete, r.steps_planned, safe));
    } else if (r.status == "refused") {
      finish("refused", fmt::format("run {} of {} ({}): {}; nothing was moved", run.index + 1, n,
                                    run.config, r.faults.front()));
    } else {
      finish("fault", fmt::format("run {} of {} ({}): {}; {}", run.index + 1, n, run.config,
                                  r.faults.empty() ? "device fault" : r.faults.front(), safe));
    }
    break;
  }
  if (status == "complete" && sum.stop_reason.empty())
    message = fmt::format("{} of {} runs complete", n, n);
  sum.status = status;
  sum.message = message;
  sum.in_progress = false;
  sum.wall_time_s = m.previous_wall_s + (SteadyS() - m.start_wall_s);
  m.console = nullptr;
  return m.WriteJson();
}

}  // namespace samara::runtime
