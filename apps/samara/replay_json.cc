#include "apps/samara/replay_json.h"

#include <cmath>
#include <filesystem>

#include "apps/samara/fit_json.h"
#include "apps/samara/sysid_cli_support.h"
#include "lib/hil/hil_session.h"
#include "lib/replay/replay_files.h"

namespace samara::cli {
namespace {

using nlohmann::json;

// Row i of a CSV written without comment lines is on line i + 2.
std::vector<int> Lines(size_t n) {
  std::vector<int> lines(n);
  for (size_t i = 0; i < n; ++i) lines[i] = static_cast<int>(i) + 2;
  return lines;
}

std::vector<int> LinesOf(const std::vector<size_t>& rows) {
  std::vector<int> lines;
  for (size_t r : rows) lines.push_back(static_cast<int>(r) + 2);
  return lines;
}

void Truth(const std::optional<replay::SimTruth>& t, std::initializer_list<const char*> keys,
           json* out) {
  if (!t) return;
  json truth = json::object();
  for (const char* k : keys)
    if (auto v = t->Get(k)) truth[k] = *v;
  if (!truth.empty()) (*out)["truth"] = std::move(truth);
}

// Marks `o` not identified when it carries a non-finite number.
void CheckFinite(json* o, const std::string& fit, replay::ReplayResult* r) {
  if (auto key = FirstNonFinite(*o, fit)) {
    (*o)["converged"] = false;
    const std::string reason = "the fit produced a non-finite " + *key;
    (*o)["reason"] = reason;
    r->not_identified.push_back({fit, reason});
  }
}

}  // namespace

json ReplayJson(replay::ReplayResult* result, const std::string& out_dir) {
  replay::ReplayResult& r = *result;
  auto file = [&](const std::string& name) {
    return (std::filesystem::path(out_dir) / name).string();
  };
  json out;
  out["command"] = "replay";
  json ctcq = json::array();
  for (const replay::CtcqResult& c : r.ctcq) {
    json e = CtcqConfigJson(c.config, c.wing, c.beta_deg, c.fit, LinesOf(c.rows),
                            file(replay::PointsFileName("wing")));
    if (c.C_T_truth) e["truth"] = {{"C_T", *c.C_T_truth}, {"C_Q", *c.C_Q_truth}};
    // The SEs above include the shared bias knots' error; these are the
    // fit's alone (what `sysid ctcq` gives for points_wing.csv).
    e["C_T_se_fit"] = c.C_T_se_fit;
    e["C_Q_se_fit"] = c.C_Q_se_fit;
    CheckFinite(&e, "ctcq " + c.config, &r);
    ctcq.push_back(std::move(e));
  }
  out["ctcq"] = std::move(ctcq);
  if (r.wing) {
    json w = LiftDragFitJson(r.wing->fit, Lines(r.wing->fit.configs.size()),
                             LiftDragMethodName(sysid::LiftDragMethod::kCeres));
    w["command"] = "sysid wing";
    w["coeffs"] = file(replay::PointsFileName("coeffs"));
    w["geometry"] = file("geometry.csv");
    Truth(r.wing_truth, {"C_L0", "C_L1", "C_D0", "C_D1", "rho"}, &w);
    CheckFinite(&w, "wing", &r);
    out["wing"] = std::move(w);
  }
  if (r.tare) {
    json t =
        TareFitJson(*r.tare, Lines(r.tare_points.size()), file(replay::PointsFileName("tare")));
    t["command"] = "sysid tare";
    t["input"] = file(replay::PointsFileName("tare"));
    t["k_d_se_fit"] = r.tare_k_d_se_fit;
    Truth(r.tare_truth, {"k_d"}, &t);
    CheckFinite(&t, "tare", &r);
    out["tare"] = std::move(t);
  }
  if (r.motor) {
    json m =
        MotorFitJson(*r.motor, Lines(r.motor_points.size()), file(replay::PointsFileName("motor")));
    m["command"] = "sysid motor";
    m["input"] = file(replay::PointsFileName("motor"));
    Truth(r.motor_truth, {"k_m", "R_m", "count"}, &m);
    CheckFinite(&m, "motor", &r);
    out["motor"] = std::move(m);
  }
  if (r.prop) {
    const std::string input = file(replay::PointsFileName("prop"));
    const std::vector<int> lines = Lines(r.prop_points.size());
    json p = r.prop->with_motor ? MotorPropellerFitJson(*r.prop->with_motor, lines, input)
                                : PropellerFitJson(*r.prop->alone, lines, input);
    p["command"] = "sysid prop";
    p["input"] = input;
    p["k_d"] = r.prop->k_d;
    p["k_d_se"] = r.prop->k_d_se;
    p["k_d_source"] = r.prop->k_d_source;
    p["motor_source"] = r.prop->motor_source;
    p["motor_uncertainty_included"] = r.prop->motor_uncertainty_included;
    if (r.prop->se_given_motor.size() == 4) {
      const char* names[4] = {"c1", "c2", "c3", "kappa_p"};
      json given = json::object();
      for (int i = 0; i < 4; ++i) {
        const double se = r.prop->se_given_motor[i];
        given[names[i]] = std::isfinite(se) ? json(se) : json(nullptr);
      }
      p["se_given_motor"] = std::move(given);
    }
    Truth(r.prop_truth, {"c1", "c2", "c3", "kappa_p", "r_p", "r_m", "k_d"}, &p);
    CheckFinite(&p, "prop", &r);
    out["prop"] = std::move(p);
  }
  json logs = json::array();
  for (const replay::LogSummary& s : r.logs) {
    json l = {{"log", s.log},         {"messages", s.messages}, {"lost", s.lost},
              {"points", s.points},   {"kind", s.kind},         {"config", s.config},
              {"windows", s.windows}, {"complete", s.complete}, {"warnings", s.warnings}};
    l["error"] = s.error.empty() ? json(nullptr) : json(s.error);
    logs.push_back(std::move(l));
  }
  out["logs"] = std::move(logs);
  out["rho"] = r.rho_kg_per_m3;
  out["rho_source"] = r.rho_source;
  out["notes"] = r.notes;
  json failed = json::array();
  for (const replay::NotIdentified& n : r.not_identified)
    failed.push_back({{"fit", n.fit}, {"reason", n.reason}});
  out["not_identified"] = std::move(failed);
  if (r.hil) out["hil"] = hil::HilJson(r.hil->hil.session, replay::kReportFile);
  out["report"] = replay::kReportFile;
  return out;
}

}  // namespace samara::cli
