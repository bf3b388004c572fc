#include "lib/replay/pipeline.h"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <filesystem>
#include <limits>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <numbers>
#include <set>
#include <thread>

#include "lib/campaign/plan.h"
#include "lib/campaign/log_name.h"
#include "lib/common/file_io.h"
#include "lib/common/progress_line.h"
#include "lib/models/revolving_wing.h"
#include "lib/replay/log_reduction.h"
#include "lib/replay/recorded_run.h"
#include "lib/replay/reduction_report.h"
#include "lib/replay/rig_settings.h"

namespace samara::replay {
namespace fs = std::filesystem;

std::optional<double> Compared::error_in_se() const {
  if (!truth || !(se > 0.0) || !std::isfinite(se)) return std::nullopt;
  return (value - *truth) / se;
}

Result<std::vector<ReplayInput>> ListReplayInputs(const std::vector<std::string>& args) {
  std::vector<ReplayInput> out;
  if (args.empty()) return InvalidArgumentError("no campaign folder or log to replay");
  for (const std::string& arg : args) {
    std::error_code ec;
    const fs::file_status st = fs::status(arg, ec);
    if (ec || !fs::exists(st)) return NotFoundError(arg + ": no such file or folder");
    if (!fs::is_directory(st)) {
      ReplayInput log;
      log.path = arg;
      out.push_back(std::move(log));
      continue;
    }
    const std::string json_path = (fs::path(arg) / "campaign.json").string();
    Result<std::string> text = ReadFileToString(json_path);
    if (!text.ok()) {
      return InvalidArgumentError(fmt::format(
          "{}: a folder without campaign.json (what `samara run` writes); give its logs instead",
          arg));
    }
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(*text);
    } catch (const nlohmann::json::exception& e) {
      std::string reason = e.what();
      const auto bracket = reason.find("] ");
      if (bracket != std::string::npos) reason = reason.substr(bracket + 2);
      return InvalidArgumentError(fmt::format("{}: not valid JSON: {}", json_path, reason));
    }
    if (!j.is_object() || !j.contains("runs") || !j["runs"].is_array()) {
      return InvalidArgumentError(json_path +
                                  ": no \"runs\" list (not a samara run campaign.json)");
    }
    const std::string status = j.value("status", std::string());
    size_t i = 0;
    for (const nlohmann::json& r : j["runs"]) {
      if (!r.is_object() || !r.contains("log") || !r["log"].is_string()) {
        return InvalidArgumentError(fmt::format("{}: runs[{}] has no \"log\"", json_path, i));
      }
      const std::string name = r["log"].get<std::string>();
      if (Status plain = campaign::CheckCampaignLogName(name); !plain.ok()) {
        return InvalidArgumentError(
            fmt::format("{}: runs[{}]: {}; refusing the campaign", json_path, i, plain.message()));
      }
      ReplayInput in;
      in.path = (fs::path(arg) / name).string();
      // A shipped campaign keeps its logs xz-compressed beside campaign.json.
      if (!fs::exists(in.path, ec) && fs::exists(in.path + ".xz", ec)) in.path += ".xz";
      if (r.contains("lost") && r["lost"].is_number_unsigned()) in.recorder_lost = r["lost"];
      in.campaign_status = status;
      if (r.contains("kind") && r["kind"].is_string()) in.kind = r["kind"];
      in.listed_by = json_path;
      out.push_back(std::move(in));
      ++i;
    }
    if (i == 0) return InvalidArgumentError(json_path + ": lists no runs");
  }
  return out;
}

namespace {

// "LOG: why", without naming LOG twice when `why` names it already.
std::string Named(const std::string& log, const std::string& why) {
  return why.rfind(log, 0) == 0 ? why : log + ": " + why;
}

// What one log gave (filled by a worker).
struct LogOutcome {
  LogSummary summary;
  bool deferred = false;  // prop runs wait for their campaign's k_d
  std::vector<WingRow> wing;
  std::vector<TareRow> tare;
  std::vector<MotorRow> motor;
  std::vector<PropRow> prop;
  int hil = 0;
  std::string rig_toml, rig_source, plan_toml;
  std::set<std::string> kinds;
  std::optional<PlatformDrag> k_d;
};

uint64_t WindowLosses(const LogReduction& red) {
  uint64_t lost = 0;
  for (const RunReduction& rr : red.runs) {
    for (const reduction::MeasureWindow& w : rr.windows.windows) {
      lost += static_cast<uint64_t>(std::max<int64_t>(0, w.wrench_count.lost)) +
              static_cast<uint64_t>(std::max<int64_t>(0, w.power_count.lost));
    }
  }
  return lost;
}

int64_t KnotBase(size_t log, size_t run) {
  return static_cast<int64_t>(log) * 1'000'000 + static_cast<int64_t>(run) * 1'000;
}

// The bias line's weights at `utime` (BiasModel::At's interpolation).
BiasShare ShareOf(const std::vector<reduction::BiasKnot>& knots, int64_t utime, int64_t base) {
  BiasShare s;
  if (knots.empty()) return s;
  auto one = [&](size_t k) {
    s.knot_a = base + static_cast<int64_t>(k);
    s.w_a = 1.0;
    s.n_a = knots[k].n;
  };
  if (utime <= knots.front().utime) {
    one(0);
  } else if (utime >= knots.back().utime) {
    one(knots.size() - 1);
  } else {
    size_t k = 1;
    while (k < knots.size() && knots[k].utime < utime) ++k;
    const double f = static_cast<double>(utime - knots[k - 1].utime) /
                     static_cast<double>(knots[k].utime - knots[k - 1].utime);
    s.knot_a = base + static_cast<int64_t>(k - 1);
    s.knot_b = base + static_cast<int64_t>(k);
    s.w_a = 1.0 - f;
    s.w_b = f;
    s.n_a = knots[k - 1].n;
    s.n_b = knots[k].n;
  }
  return s;
}

// The per-kind dispatch: a reduced run's points into the replay's rows.
// (A new kind — e.g. HIL trials identified here — adds its case.)
void CollectPoints(size_t log_index, const RecordedLog& log, const LogReduction& red,
                   LogOutcome* o) {
  for (const RunReduction& rr : red.runs) {
    const RecordedRun& run = log.runs[rr.run];
    auto marker = [&](size_t window) -> const reduction::PhaseMarker& {
      return rr.windows.windows[window].marker;
    };
    auto complete = [&](size_t window) { return rr.windows.windows[window].complete; };
    for (const auto& p : rr.tare.points) {
      o->tare.push_back({log_index,
                         marker(p.window).config,
                         run.session_id,
                         marker(p.window).step,
                         complete(p.window),
                         p,
                         {}});
      const reduction::MeasureWindow& w = rr.windows.windows[p.window];
      o->tare.back().bias = ShareOf(rr.windows.bias.knots, (w.start_utime + w.end_utime) / 2,
                                    KnotBase(log_index, rr.run));
    }
    if (rr.kind == "wing") {
      const auto& knots = rr.windows.bias.knots;
      for (const auto& p : rr.wing.points) {
        const auto& m = marker(p.window);
        o->wing.push_back(
            {log_index, m.config, m.wing, m.beta_deg, m.step, complete(p.window), p, {}});
        const reduction::MeasureWindow& w = rr.windows.windows[p.window];
        o->wing.back().bias =
            ShareOf(knots, (w.start_utime + w.end_utime) / 2, KnotBase(log_index, rr.run));
      }
    } else if (rr.kind == "motor") {
      for (const auto& p : rr.motor.points) {
        const auto& m = marker(p.window);
        o->motor.push_back({log_index, m.config, m.wing, m.step, complete(p.window), p});
      }
    } else if (rr.kind == "prop") {
      for (const auto& p : rr.prop.points) {
        const auto& m = marker(p.window);
        o->prop.push_back({log_index, m.config, m.step, complete(p.window), p});
      }
    } else if (rr.kind == "hil") {
      o->hil += static_cast<int>(rr.hil.points.size());
    }
  }
}

std::string JoinKinds(const std::set<std::string>& kinds) {
  std::string s;
  for (const std::string& k : kinds) s += (s.empty() ? "" : "+") + k;
  return s;
}

// Reads and reduces one log; prop runs without k_d are deferred.
void ProcessLog(size_t index, const ReplayInput& in, const std::optional<double>& k_d,
                bool allow_defer, LogOutcome* o) {
  LogSummary& s = o->summary;
  s.log = in.path;
  Result<RecordedLog> log = ReadRecordedLog(in.path);
  if (!log.ok()) {
    s.error = log.status().message();
    return;
  }
  s.messages = log->read.events;
  s.bytes = log->bytes;
  if (log->read.truncated_tail || log->read.corrupt_events > 0) {
    s.damage =
        fmt::format("{}{}{}; the {} events before {} were reduced",
                    log->read.truncated_tail ? "cut short mid-event (a crash mid-write?)" : "",
                    log->read.truncated_tail && log->read.corrupt_events ? ", " : "",
                    log->read.corrupt_events
                        ? fmt::format("{} corrupt stretches skipped", log->read.corrupt_events)
                        : "",
                    log->read.events, log->read.truncated_tail ? "the cut" : "and between them");
  }
  for (const RecordedRun& run : log->runs) {
    if (!run.kind.empty()) o->kinds.insert(run.kind);
    if (s.config.empty()) s.config = run.config;
    if (s.session_id == 0) s.session_id = run.session_id;
    if (o->rig_toml.empty() && !run.rig_toml.empty()) {
      o->rig_toml = run.rig_toml;
      o->rig_source = run.rig_source;
    }
    if (o->plan_toml.empty()) o->plan_toml = run.plan_toml;
  }
  s.kind = JoinKinds(o->kinds);
  if (o->kinds.count("prop") && !k_d && allow_defer) {
    o->deferred = true;
    return;
  }
  ReduceOptions ropt;
  if (o->kinds.count("prop") && k_d) ropt.k_d_N_m_s2 = *k_d;
  Result<LogReduction> red = ReduceRecordedLog(*log, ropt);
  if (!red.ok()) {
    s.error = red.status().message();
    return;
  }
  o->k_d = red->k_d;
  s.windows = red->windows;
  s.complete = red->complete;
  s.incomplete = red->incomplete;
  s.unusable = red->unusable;
  s.lost = in.recorder_lost + WindowLosses(*red);
  CollectPoints(index, *log, *red, o);
  s.points = o->wing.size() + o->tare.size() + o->motor.size() + o->prop.size() +
             static_cast<size_t>(o->hil);
  s.warnings = Warnings(*log, *red);
  if (red->complete == 0) s.error = DescribeNoData(*log, *red);
}

// Runs ProcessLog over `todo` on up to `jobs` threads, reporting progress
// from the calling thread.
void ProcessAll(const std::vector<ReplayInput>& inputs, const std::vector<size_t>& todo,
                const std::vector<std::optional<double>>& k_d, bool allow_defer, int jobs,
                const ReplayOptions& options, ReplayProgress* progress,
                std::vector<LogOutcome>* outcomes) {
  std::atomic<size_t> next{0};
  std::mutex mu;
  std::condition_variable cv;
  size_t done = 0;
  uint64_t bytes_done = 0;
  auto worker = [&] {
    for (;;) {
      const size_t k = next.fetch_add(1);
      if (k >= todo.size()) return;
      const size_t i = todo[k];
      ProcessLog(i, inputs[i], k_d[i], allow_defer, &(*outcomes)[i]);
      std::lock_guard<std::mutex> lock(mu);
      ++done;
      bytes_done += (*outcomes)[i].summary.bytes;
      cv.notify_all();
    }
  };
  const int n = std::max(1, std::min<int>(jobs, static_cast<int>(todo.size())));
  std::vector<std::thread> threads;
  for (int t = 0; t < n; ++t) threads.emplace_back(worker);
  {
    std::unique_lock<std::mutex> lock(mu);
    const size_t base = progress->logs_done;
    const uint64_t base_bytes = progress->bytes_done;
    while (done < todo.size()) {
      cv.wait_for(lock, std::chrono::milliseconds(200));
      progress->logs_done = base + done;
      progress->bytes_done = base_bytes + bytes_done;
      if (options.progress) {
        lock.unlock();
        options.progress(*progress);
        lock.lock();
      }
    }
  }
  for (std::thread& t : threads) t.join();
}

void AddNotIdentified(ReplayResult* r, std::string fit, const sysid::Identification& id) {
  if (!id.identified()) r->not_identified.push_back({std::move(fit), id.reason});
}

std::optional<SimTruth> TruthOf(const LogOutcome& o) {
  if (o.rig_toml.empty()) return std::nullopt;
  auto t = ParseSimTruth(o.rig_toml, o.rig_source);
  if (!t.ok()) return std::nullopt;
  return *t;
}

// See CtcqResult: the shared bias knots' error added to the fit's SE.
// The variance a through-origin slope on Ω² (Σ y Ω² / Σ Ω⁴) takes from
// the bias knots its points share: Σ_knots σ² / n_knot (Σ_k Ω_k² w_k / Σ Ω⁴)²,
// σ the load cell's per-sample SD on that axis (the windows' RMS SD).
double SharedBiasVariance(const std::vector<double>& omega, const std::vector<double>& sd,
                          const std::vector<BiasShare>& shares) {
  double s4 = 0.0, var = 0.0;
  for (size_t k = 0; k < omega.size(); ++k) {
    s4 += std::pow(omega[k], 4);
    var += sd[k] * sd[k];
  }
  if (!(s4 > 0.0) || omega.empty()) return 0.0;
  var /= omega.size();
  std::map<int64_t, std::pair<double, int>> gain;  // knot → (Σ Ω² w / Σ Ω⁴, samples)
  for (size_t k = 0; k < omega.size(); ++k) {
    const double w2 = omega[k] * omega[k];
    const BiasShare& b = shares[k];
    if (b.knot_a >= 0) gain[b.knot_a] = {gain[b.knot_a].first + w2 * b.w_a / s4, b.n_a};
    if (b.knot_b >= 0) gain[b.knot_b] = {gain[b.knot_b].first + w2 * b.w_b / s4, b.n_b};
  }
  double out = 0.0;
  for (const auto& [knot, g] : gain)
    if (g.second > 0) out += g.first * g.first * var / g.second;
  return std::isfinite(out) ? out : 0.0;
}

void AddVariance(sysid::Estimate* e, double var) {
  if (std::isfinite(e->se)) e->se = std::sqrt(e->se * e->se + var);
}

// See CtcqResult: the shared bias knots' error added to the fit's SE.
void AddBiasUncertainty(const std::vector<WingRow>& rows, CtcqResult* c) {
  c->C_T_se_fit = c->fit.C_T.se;
  c->C_Q_se_fit = c->fit.C_Q.se;
  std::vector<double> omega, sd_t, sd_q;
  std::vector<BiasShare> shares;
  for (size_t i : c->rows) {
    omega.push_back(rows[i].point.omega_rad_per_s.mean);
    sd_t.push_back(rows[i].point.thrust_N.sd);
    sd_q.push_back(rows[i].point.torque_Nm.sd);
    shares.push_back(rows[i].bias);
  }
  AddVariance(&c->fit.C_T, SharedBiasVariance(omega, sd_t, shares));
  AddVariance(&c->fit.C_Q, SharedBiasVariance(omega, sd_q, shares));
}

void FitCtcq(ReplayResult* r) {
  std::map<std::string, size_t> index;
  for (size_t i = 0; i < r->wing_points.size(); ++i) {
    const WingRow& row = r->wing_points[i];
    auto [it, inserted] = index.try_emplace(row.config, r->ctcq.size());
    if (inserted) r->ctcq.push_back({row.config, row.wing, row.beta_deg, {}, 0.0, 0.0, {}, {}, {}});
    r->ctcq[it->second].rows.push_back(i);
  }
  std::vector<CtcqResult> fitted;
  for (CtcqResult& c : r->ctcq) {
    std::vector<sysid::ThrustTorquePoint> points;
    for (size_t i : c.rows) {
      const auto& p = r->wing_points[i].point;
      points.push_back({p.omega_rad_per_s.mean, p.thrust_N.mean, p.torque_Nm.mean});
    }
    Result<sysid::ThrustTorqueFit> fit = sysid::FitThrustTorqueCoefficients(points);
    if (!fit.ok()) {
      r->notes.push_back(fmt::format("ctcq {}: not fitted: {}", c.config, fit.status().message()));
      continue;
    }
    c.fit = std::move(*fit);
    AddBiasUncertainty(r->wing_points, &c);
    AddNotIdentified(r, "ctcq " + c.config, c.fit.identification);
    fitted.push_back(std::move(c));
  }
  r->ctcq = std::move(fitted);
}

// The geometry tables of the plans the wing logs carry, by wing name.
std::map<std::string, campaign::WingStations> PlanGeometries(
    const std::vector<LogOutcome>& outcomes, std::vector<std::string>* notes) {
  std::map<std::string, campaign::WingStations> out;
  std::set<std::string> parsed;
  for (const LogOutcome& o : outcomes) {
    if (o.wing.empty() || o.plan_toml.empty() || !parsed.insert(o.plan_toml).second) continue;
    auto plan = campaign::ParsePlan(o.plan_toml, "the plan in " + o.summary.log, "");
    if (!plan.ok()) {
      notes->push_back("wing geometry: " + plan.status().message());
      continue;
    }
    for (const auto& [name, stations] : plan->geometry) {
      auto [it, inserted] = out.try_emplace(name, stations);
      if (!inserted && (it->second.r_m != stations.r_m || it->second.chord_m != stations.chord_m)) {
        notes->push_back(fmt::format(
            "wing geometry: wing '{}' differs between the plans of the logs; the first is used",
            name));
      }
    }
  }
  return out;
}

void FitWing(const std::vector<LogOutcome>& outcomes, ReplayResult* r) {
  if (r->ctcq.empty()) return;
  const auto stations = PlanGeometries(outcomes, &r->notes);
  WingResult w;
  std::set<std::string> added;
  std::vector<std::string> missing;
  for (const CtcqResult& c : r->ctcq) {
    auto it = stations.find(c.wing);
    if (it == stations.end()) {
      missing.push_back(c.config);
      continue;
    }
    if (added.insert(c.wing).second) {
      auto g = models::WingGeometry::FromStations(c.wing, it->second.r_m, it->second.chord_m);
      if (!g.ok()) {
        r->notes.push_back(fmt::format("wing '{}': {}", c.wing, g.status().message()));
        return;
      }
      w.geometries.push_back(std::move(*g));
    }
    w.configs.emplace_back(c.config, c.wing, c.beta_deg * std::numbers::pi / 180.0, c.fit.C_T.value,
                           c.fit.C_Q.value, c.fit.C_T.se, c.fit.C_Q.se);
  }
  if (!missing.empty()) {
    r->notes.push_back(fmt::format(
        "lift/drag: {} configuration{} without wing geometry in the logs' plan (logs recorded "
        "without a plan, e.g. by samara drive): {}",
        missing.size(), missing.size() == 1 ? "" : "s", fmt::join(missing, ", ")));
  }
  if (w.configs.size() < 3) {
    r->notes.push_back(fmt::format(
        "lift/drag {{C_L0, C_L1, C_D0, C_D1}}: not fitted: {} configuration{} with geometry; "
        "Eq. 21 needs at least 3",
        w.configs.size(), w.configs.size() == 1 ? "" : "s"));
    return;
  }
  sysid::LiftDragFitOptions fo;
  fo.rho_kg_per_m3 = r->rho_kg_per_m3;
  auto fit = sysid::FitLiftDragCoefficients(w.configs, w.geometries, fo);
  if (!fit.ok()) {
    r->notes.push_back("lift/drag: not fitted: " + fit.status().message());
    return;
  }
  w.fit = std::move(*fit);
  AddNotIdentified(r, "wing", w.fit.identification);
  r->wing = std::move(w);
}

// Truth C_T, C_Q of every configuration whose wing geometry is known.
void CtcqTruth(const std::vector<LogOutcome>& outcomes, ReplayResult* r) {
  if (!r->wing_truth) return;
  const SimTruth& t = *r->wing_truth;
  auto l0 = t.Get("C_L0"), l1 = t.Get("C_L1"), d0 = t.Get("C_D0"), d1 = t.Get("C_D1");
  if (!l0 || !l1 || !d0 || !d1) return;
  std::vector<std::string> ignored;
  const auto stations = PlanGeometries(outcomes, &ignored);
  const double rho = t.Get("rho").value_or(models::kAirDensity20C);
  for (CtcqResult& c : r->ctcq) {
    auto it = stations.find(c.wing);
    if (it == stations.end()) continue;
    auto g = models::WingGeometry::FromStations(c.wing, it->second.r_m, it->second.chord_m);
    if (!g.ok()) continue;
    auto k = models::PredictWingCoefficients(*g, {*l0, *l1, *d0, *d1},
                                             c.beta_deg * std::numbers::pi / 180.0, rho);
    if (!k.ok()) continue;
    c.C_T_truth = k->C_T;
    c.C_Q_truth = k->C_Q;
  }
}

void FitTare(ReplayResult* r) {
  if (r->tare_points.empty()) return;
  std::vector<sysid::TarePoint> pts;
  for (const TareRow& t : r->tare_points)
    pts.push_back({t.point.omega_rad_per_s.mean, t.point.torque_Nm.mean});
  auto fit = sysid::FitPlatformDrag(pts);
  if (!fit.ok()) {
    r->notes.push_back("tare k_d: not fitted: " + fit.status().message());
    return;
  }
  // k_d = −slope of τ_z on Ω²: the same shared-bias term as C_Q's.
  std::vector<double> omega, sd;
  std::vector<BiasShare> shares;
  for (const TareRow& t : r->tare_points) {
    omega.push_back(t.point.omega_rad_per_s.mean);
    sd.push_back(t.point.torque_Nm.sd);
    shares.push_back(t.bias);
  }
  r->tare_k_d_se_fit = fit->k_d.se;
  AddVariance(&fit->k_d, SharedBiasVariance(omega, sd, shares));
  AddNotIdentified(r, "tare", fit->identification);
  r->tare = std::move(*fit);
}

void FitMotor(ReplayResult* r) {
  if (r->motor_points.empty()) return;
  std::vector<sysid::MotorPoint> pts;
  for (const MotorRow& m : r->motor_points)
    pts.push_back({m.point.u_m_V.mean, m.point.current_A.mean, m.point.omega_rad_per_s.mean});
  auto fit = sysid::FitMotorConstants(pts);
  if (!fit.ok()) {
    r->notes.push_back("motor k_m, R_m: not fitted: " + fit.status().message());
    return;
  }
  AddNotIdentified(r, "motor", fit->identification);
  r->motor = std::move(*fit);
}

// The propeller fit takes k_m and R_m as exact; here they are estimates of
// the same replay, so their covariance is carried into the propeller's by
// the delta method: Σ_θ += S Σ_m Sᵀ, S = ∂θ/∂(k_m, R_m) by central
// differences of the refit (one SE each way). Without it c3's SE is far too
// small (it moves with k_m almost one to one).
void AddMotorUncertainty(const std::vector<sysid::MotorPropellerPoint>& pts,
                         const sysid::MotorFit& motor, const sysid::PropellerFitOptions& fo,
                         sysid::MotorPropellerFit* fit, PropResult* p) {
  auto theta = [](const sysid::MotorPropellerFit& f) {
    return Eigen::Vector4d(f.c1.value, f.c2.value, f.c3.value, f.kappa_p.value);
  };
  p->se_given_motor = {fit->c1.se, fit->c2.se, fit->c3.se, fit->kappa_p.se};
  Eigen::Matrix<double, 4, 2> sens;
  const double base[2] = {motor.k_m.value, motor.R_m.value};
  const double step[2] = {motor.k_m.se, motor.R_m.se};
  for (int j = 0; j < 2; ++j) {
    if (!(step[j] > 0.0) || !std::isfinite(step[j])) return;
    Eigen::Vector4d at[2];
    for (int side = 0; side < 2; ++side) {
      double v[2] = {base[0], base[1]};
      v[j] += side == 0 ? step[j] : -step[j];
      auto f = sysid::FitMotorPropeller(pts, {v[0], v[1]}, fo);
      if (!f.ok() || !f->identification.identified()) return;
      at[side] = theta(*f);
    }
    sens.col(j) = (at[0] - at[1]) / (2.0 * step[j]);
  }
  const Eigen::Matrix4d added = sens * motor.covariance * sens.transpose();
  if (!added.allFinite()) return;
  fit->covariance += added;
  sysid::Estimate* e[4] = {&fit->c1, &fit->c2, &fit->c3, &fit->kappa_p};
  for (int i = 0; i < 4; ++i) {
    if (std::isfinite(e[i]->se)) e[i]->se = std::sqrt(e[i]->se * e[i]->se + added(i, i));
  }
  fit->identification.covariance += " + the motor constants' covariance (delta method)";
  p->motor_uncertainty_included = true;
}

void FitProp(const std::vector<LogOutcome>& outcomes, ReplayResult* r) {
  if (r->prop_points.empty()) return;
  PropResult p;
  // r_p from the rig file of the first prop log.
  for (const LogOutcome& o : outcomes) {
    if (o.prop.empty() || o.rig_toml.empty()) continue;
    auto rig = ParseRigSettings(o.rig_toml, o.rig_source);
    if (rig.ok() && rig->propeller_radius_m) {
      p.spec.radius_m = *rig->propeller_radius_m;
      p.spec_source = o.rig_source;
    }
    if (o.k_d) {
      p.k_d = o.k_d->k_d_N_m_s2;
      p.k_d_se = o.k_d->k_d_se;
      p.k_d_source = o.k_d->source;
    }
    break;
  }
  p.spec.rho_kg_per_m3 = r->rho_kg_per_m3;
  if (!(p.spec.radius_m > 0.0)) {
    r->notes.push_back(
        "propeller: not fitted: the logs' rig file gives no propeller radius r_p ([propeller] or "
        "[sim.propeller] r_p)");
    return;
  }
  bool omega_everywhere = true;
  for (const PropRow& row : r->prop_points) omega_everywhere &= row.point.omega_rad_per_s.ok();
  if (r->motor && r->motor->identification.identified()) {
    std::vector<sysid::MotorPropellerPoint> pts;
    for (const PropRow& row : r->prop_points) {
      sysid::MotorPropellerPoint q{row.point.u_m_V.mean, row.point.v_s_m_per_s,
                                   row.point.thrust_N.mean, std::nullopt};
      if (omega_everywhere) q.omega_rad_per_s = row.point.omega_rad_per_s.mean;
      pts.push_back(q);
    }
    sysid::PropellerFitOptions fo;
    fo.spec = p.spec;
    auto fit = sysid::FitMotorPropeller(pts, r->motor->constants(), fo);
    if (!fit.ok()) {
      r->notes.push_back("propeller: not fitted: " + fit.status().message());
      return;
    }
    p.motor_driven = true;
    p.motor_source = "the motor fit of this replay";
    AddMotorUncertainty(pts, *r->motor, fo, &*fit, &p);
    p.with_motor = std::move(*fit);
  } else if (omega_everywhere) {
    std::vector<sysid::PropellerPoint> pts;
    for (const PropRow& row : r->prop_points) {
      pts.push_back({row.point.omega_rad_per_s.mean, row.point.v_s_m_per_s, row.point.thrust_N.mean,
                     std::nullopt});
    }
    sysid::PropellerFitOptions fo;
    fo.spec = p.spec;
    auto fit = sysid::FitPropeller(pts, fo);
    if (!fit.ok()) {
      r->notes.push_back("propeller: not fitted: " + fit.status().message());
      return;
    }
    p.alone = std::move(*fit);
    r->notes.push_back(
        "propeller: no motor fit in this replay (replay the motor sweep with it): c1, c2 from the "
        "measured omega alone; c3 and kappa_p need the motor constants");
  } else {
    r->notes.push_back(
        "propeller: not fitted: no motor fit in this replay and omega was not logged on every "
        "point");
    return;
  }
  AddNotIdentified(r, "prop", p.identification());
  r->prop = std::move(p);
}

// k_d per session (campaign) from the tare points of its logs: the k_d its
// propeller runs are reduced with (so a log holding propeller runs gives none).
std::map<int64_t, PlatformDrag> SessionDrag(const std::vector<LogOutcome>& outcomes) {
  std::map<int64_t, std::vector<sysid::TarePoint>> tare_by_session;
  for (const LogOutcome& o : outcomes) {
    if (o.kinds.count("prop") > 0) continue;
    for (const TareRow& t : o.tare) {
      tare_by_session[o.summary.session_id].push_back(
          {t.point.omega_rad_per_s.mean, t.point.torque_Nm.mean});
    }
  }
  std::map<int64_t, PlatformDrag> drag;
  for (auto& [session, pts] : tare_by_session) {
    auto fit = sysid::FitPlatformDrag(pts);
    if (fit.ok() && fit->identification.identified()) {
      drag[session] = {fit->k_d.value, fit->k_d.se, fit->n,
                       fmt::format("the tare of the same campaign ({} points)", fit->n)};
    }
  }
  return drag;
}

Result<ReplayResult> Identify(const std::vector<ReplayInput>& inputs,
                              std::vector<LogOutcome> outcomes, const ReplayOptions& options,
                              ReplayProgress* progress);

}  // namespace

std::vector<Compared> ReplayResult::Comparisons() const {
  std::vector<Compared> out;
  auto truth = [](const std::optional<SimTruth>& t, const char* key) -> std::optional<double> {
    return t ? t->Get(key) : std::nullopt;
  };
  for (const CtcqResult& c : ctcq) {
    out.push_back({"C_T " + c.config, "N·s²", c.fit.C_T.value, c.fit.C_T.se, c.C_T_truth});
    out.push_back({"C_Q " + c.config, "N·m·s²", c.fit.C_Q.value, c.fit.C_Q.se, c.C_Q_truth});
  }
  if (wing) {
    const auto& f = wing->fit;
    out.push_back({"C_L0", "-", f.C_L0.value, f.C_L0.se, truth(wing_truth, "C_L0")});
    out.push_back({"C_L1", "-", f.C_L1.value, f.C_L1.se, truth(wing_truth, "C_L1")});
    out.push_back({"C_D0", "-", f.C_D0.value, f.C_D0.se, truth(wing_truth, "C_D0")});
    out.push_back({"C_D1", "-", f.C_D1.value, f.C_D1.se, truth(wing_truth, "C_D1")});
  }
  if (tare)
    out.push_back({"k_d", "N·m·s²", tare->k_d.value, tare->k_d.se, truth(tare_truth, "k_d")});
  if (motor) {
    out.push_back({"k_m", "V·s/rad", motor->k_m.value, motor->k_m.se, truth(motor_truth, "k_m")});
    out.push_back({"R_m", "Ω", motor->R_m.value, motor->R_m.se, truth(motor_truth, "R_m")});
  }
  if (prop) {
    auto add = [&](const char* name, const char* unit, const sysid::Estimate& e) {
      out.push_back({name, unit, e.value, e.se, truth(prop_truth, name)});
    };
    if (prop->with_motor) {
      add("c1", "N·s²", prop->with_motor->c1);
      add("c2", "-", prop->with_motor->c2);
      add("c3", "N·m·s²", prop->with_motor->c3);
      add("kappa_p", "-", prop->with_motor->kappa_p);
    } else {
      add("c1", "N·s²", prop->alone->c1);
      add("c2", "-", prop->alone->c2);
      if (prop->alone->c3) add("c3", "N·m·s²", *prop->alone->c3);
      if (prop->alone->kappa_p) add("kappa_p", "-", *prop->alone->kappa_p);
    }
  }
  return out;
}

Result<ReplayResult> Replay(const std::vector<ReplayInput>& inputs, const ReplayOptions& options) {
  if (inputs.empty()) return InvalidArgumentError("no log to replay");
  const int jobs = options.jobs > 0
                       ? options.jobs
                       : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  ReplayProgress progress;
  progress.logs_total = inputs.size();
  for (const ReplayInput& in : inputs) {
    std::error_code ec;
    const auto size = fs::file_size(in.path, ec);
    if (!ec) progress.bytes_total += size;
  }
  progress.stage = "reading logs";
  if (options.progress) options.progress(progress);

  std::vector<LogOutcome> outcomes(inputs.size());
  // Logs a campaign.json lists as propeller runs wait for their tare (read
  // once, after it); any other log is read first, and one that turns out to
  // hold propeller runs without its k_d is read again after the tares.
  std::vector<size_t> first, listed_prop;
  for (size_t i = 0; i < inputs.size(); ++i)
    (inputs[i].kind == "prop" ? listed_prop : first).push_back(i);
  std::vector<std::optional<double>> no_k_d(inputs.size());
  ProcessAll(inputs, first, no_k_d, true, jobs, options, &progress, &outcomes);
  for (size_t i : listed_prop) outcomes[i].deferred = true;

  // Propeller runs: k_d from the tare of their own campaign (session).
  std::vector<size_t> deferred;
  for (size_t i = 0; i < outcomes.size(); ++i)
    if (outcomes[i].deferred) deferred.push_back(i);
  if (!deferred.empty()) {
    std::vector<std::optional<double>> k_d(inputs.size());
    const std::map<int64_t, PlatformDrag> drag = SessionDrag(outcomes);
    // A log listed as a prop run but not read yet: its session is that of
    // the campaign it was listed with (one campaign.json, one session).
    std::map<std::string, int64_t> session_of_listing;
    for (size_t i = 0; i < outcomes.size(); ++i) {
      if (!inputs[i].listed_by.empty() && outcomes[i].summary.session_id != 0)
        session_of_listing.try_emplace(inputs[i].listed_by, outcomes[i].summary.session_id);
    }
    size_t reread = 0;
    for (size_t i : deferred) {
      int64_t session = outcomes[i].summary.session_id;
      if (session == 0) {
        auto s = session_of_listing.find(inputs[i].listed_by);
        if (s != session_of_listing.end()) session = s->second;
      } else {
        ++reread;
      }
      auto it = drag.find(session);
      if (it != drag.end()) k_d[i] = it->second.k_d_N_m_s2;
      outcomes[i] = LogOutcome{};
    }
    progress.logs_done -= reread;
    progress.stage = "reducing propeller runs";
    ProcessAll(inputs, deferred, k_d, false, jobs, options, &progress, &outcomes);
    for (size_t i : deferred) {
      auto it = drag.find(outcomes[i].summary.session_id);
      if (it != drag.end() && outcomes[i].k_d) outcomes[i].k_d = it->second;
    }
  }

  return Identify(inputs, std::move(outcomes), options, &progress);
}

namespace {

// The replay of logs read and reduced (outcomes[i] of inputs[i]): every
// log's rows, then every fit.
Result<ReplayResult> Identify(const std::vector<ReplayInput>& inputs,
                              std::vector<LogOutcome> outcomes, const ReplayOptions& options,
                              ReplayProgress* progress_out) {
  ReplayProgress& progress = *progress_out;
  ReplayResult r;
  // Every log's rows, in log order; the truths and ρ of the first rig of each kind.
  bool any_usable = false;
  std::vector<std::string> hil_logs;
  for (size_t i = 0; i < outcomes.size(); ++i) {
    LogOutcome& o = outcomes[i];
    if (!o.summary.error.empty()) {
      r.input_problems = true;
      const std::string where =
          inputs[i].listed_by.empty() ? "" : fmt::format(" (listed in {})", inputs[i].listed_by);
      r.notes.push_back(
          fmt::format("not used{}: {}", where, Named(o.summary.log, o.summary.error)));
      // A log that gave points despite the error (no complete window) keeps none.
      o.wing.clear();
      o.tare.clear();
      o.motor.clear();
      o.prop.clear();
      o.hil = 0;
      o.summary.points = 0;
    } else {
      any_usable = true;
      if (!o.summary.damage.empty()) {
        r.input_problems = true;
        r.notes.push_back(fmt::format("{}: damaged: {}", o.summary.log, o.summary.damage));
      }
    }
    auto append = [](auto* to, auto& from) { to->insert(to->end(), from.begin(), from.end()); };
    append(&r.wing_points, o.wing);
    append(&r.tare_points, o.tare);
    append(&r.motor_points, o.motor);
    append(&r.prop_points, o.prop);
    r.hil_trials += o.hil;
    if (o.hil > 0) hil_logs.push_back(inputs[i].path);
    std::optional<SimTruth> truth = TruthOf(o);
    if (!r.wing_truth && !o.wing.empty()) r.wing_truth = truth;
    if (!r.tare_truth && !o.tare.empty()) r.tare_truth = truth;
    if (!r.motor_truth && !o.motor.empty()) r.motor_truth = truth;
    if (!r.prop_truth && !o.prop.empty()) r.prop_truth = truth;
    if (r.rho_source.empty() && truth && truth->Get("rho") && o.summary.error.empty()) {
      r.rho_kg_per_m3 = *truth->Get("rho");
      r.rho_source = "[sim] rho of " + o.rig_source;
    }
    r.logs.push_back(std::move(o.summary));
  }
  if (!any_usable) {
    std::string why;
    for (const LogSummary& s : r.logs) why += (why.empty() ? "" : "; ") + Named(s.log, s.error);
    return InvalidArgumentError("nothing to replay: " + why);
  }
  if (r.PointCount() == 0 && r.hil_trials == 0) {
    return NotFoundError("the logs hold no operating point (no complete measurement window)");
  }
  if (r.rho_source.empty()) {
    r.rho_kg_per_m3 = models::kAirDensity20C;
    r.rho_source = "default (air at 20 °C)";
  }

  progress.stage = "fitting";
  if (options.progress) options.progress(progress);
  FitCtcq(&r);
  CtcqTruth(outcomes, &r);
  FitTare(&r);
  FitMotor(&r);
  FitProp(outcomes, &r);
  if (!r.ctcq.empty()) {
    progress.stage = fmt::format("fitting lift/drag ({} configurations)", r.ctcq.size());
    if (options.progress) options.progress(progress);
  }
  FitWing(outcomes, &r);
  if (!hil_logs.empty()) {
    // The HIL session, by the code `samara hil` reports with (its logs are
    // few and small: read again here, with their windows).
    progress.stage = "HIL session";
    if (options.progress) options.progress(progress);
    Result<std::unique_ptr<HilRecording>> hil = ReadHilLogs(hil_logs);
    if (hil.ok()) {
      r.hil = std::move(*hil);
    } else {
      r.notes.push_back(fmt::format("{} HIL trial{} in the logs, no HIL session: {}", r.hil_trials,
                                    r.hil_trials == 1 ? "" : "s", hil.status().message()));
    }
  }
  return r;
}

}  // namespace

std::string FormatReplayProgress(const ReplayProgress& p, double elapsed_s) {
  const double eta_s =
      p.stage == "reading logs"
          ? EtaSeconds(static_cast<double>(p.bytes_done), static_cast<double>(p.bytes_total), elapsed_s)
          : std::numeric_limits<double>::quiet_NaN();
  return fmt::format("replay: {}, {}/{} logs, {:.0f} of {:.0f} MB, {:.1f} s, ETA {}", p.stage,
                     p.logs_done, p.logs_total, p.bytes_done / 1e6, p.bytes_total / 1e6, elapsed_s,
                     std::isfinite(eta_s) && p.bytes_done < p.bytes_total ? FormatDuration(eta_s) : "?");
}

struct IncrementalReplay::State {
  std::vector<ReplayInput> inputs;
  std::vector<LogOutcome> outcomes;
  // Logs holding propeller runs, and the k_d each was reduced with.
  std::map<size_t, std::optional<double>> prop_k_d;

  // Log i (read once already: its session is known) reduced with its
  // session's k_d, as Replay reduces a deferred log.
  void ReduceProp(size_t i, const std::map<int64_t, PlatformDrag>& drag) {
    const int64_t session = outcomes[i].summary.session_id;
    auto it = drag.find(session);
    std::optional<double> k_d;
    if (it != drag.end()) k_d = it->second.k_d_N_m_s2;
    outcomes[i] = LogOutcome{};
    ProcessLog(i, inputs[i], k_d, false, &outcomes[i]);
    if (it != drag.end() && outcomes[i].k_d) outcomes[i].k_d = it->second;
    prop_k_d[i] = k_d;
  }
};

IncrementalReplay::IncrementalReplay() : state_(std::make_unique<State>()) {}
IncrementalReplay::~IncrementalReplay() = default;
size_t IncrementalReplay::logs() const { return state_->inputs.size(); }

const LogSummary& IncrementalReplay::Add(const ReplayInput& input) {
  State& st = *state_;
  const size_t i = st.inputs.size();
  st.inputs.push_back(input);
  st.outcomes.emplace_back();
  ProcessLog(i, input, std::nullopt, true, &st.outcomes[i]);
  if (st.outcomes[i].deferred) {
    st.ReduceProp(i, SessionDrag(st.outcomes));
  } else if (!st.outcomes[i].tare.empty()) {
    // A tare moves its session's k_d: the propeller logs reduced with the
    // old one are reduced again.
    const std::map<int64_t, PlatformDrag> drag = SessionDrag(st.outcomes);
    const int64_t session = st.outcomes[i].summary.session_id;
    for (auto& [j, used] : st.prop_k_d) {
      if (st.outcomes[j].summary.session_id != session) continue;
      auto it = drag.find(session);
      const std::optional<double> now =
          it != drag.end() ? std::optional<double>(it->second.k_d_N_m_s2) : std::nullopt;
      if (now != used) st.ReduceProp(j, drag);
    }
  }
  return st.outcomes[i].summary;
}

Result<ReplayResult> IncrementalReplay::Identify() const {
  if (state_->inputs.empty()) return InvalidArgumentError("no log to replay");
  ReplayProgress progress;
  progress.logs_total = progress.logs_done = state_->inputs.size();
  return samara::replay::Identify(state_->inputs, state_->outcomes, {}, &progress);
}

}  // namespace samara::replay
