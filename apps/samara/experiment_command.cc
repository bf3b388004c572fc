// samara experiment BASELINE.toml [--prior F.json] [--configs K] --out PLAN.toml
// [--json F] — a D-optimal wing campaign for the lift/drag set (issue 9
// item 5): options → prior, candidates from lib/design's experiment design
// → the chosen configurations as a plan, with the predicted standard
// errors beside the baseline schedule's.
#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "apps/samara/command_io.h"
#include "apps/samara/commands.h"
#include "apps/samara/exit_codes.h"
#include "apps/samara/sysid_cli_support.h"
#include "lib/campaign/plan.h"
#include "lib/design/experiment.h"
#include "lib/design/settings.h"

namespace samara::cli {
namespace {

struct ExperimentCommandOptions {
  std::string baseline;
  std::string prior;
  std::string out;
  std::string json;
  std::string name;
  int configs = 0;  // 0: the fewest that reach the baseline's SEs
  bool thrust_sd_given = false, torque_sd_given = false;
  design::ExperimentOptions design;
};

void ThrowIfBad(const Status& status, int code = kExitBadInput) {
  if (!status.ok()) throw CommandError{status.message(), code};
}

nlohmann::json DesignJson(const design::PredictedDesign& d,
                          const std::vector<design::CandidateConfiguration>& configs) {
  static const char* kNames[] = {"C_L0", "C_L1", "C_D0", "C_D1"};
  nlohmann::json j;
  j["configurations"] = d.chosen.size();
  j["bench_time_s"] = d.duration_s;
  j["log_det_information"] = d.log_det_information;
  for (int p = 0; p < 4; ++p) j[std::string(kNames[p]) + "_se"] = d.se[p];
  nlohmann::json runs = nlohmann::json::array();
  for (int i : d.chosen) {
    const design::CandidateConfiguration& c = configs[i];
    runs.push_back({{"wing", c.wing}, {"beta_deg", c.beta_deg}, {"C_T", c.C_T}, {"C_Q", c.C_Q},
                    {"C_T_se", c.C_T_se}, {"C_Q_se", c.C_Q_se}, {"duration_s", c.duration_s}});
  }
  j["runs"] = std::move(runs);
  return j;
}

void RunExperiment(ExperimentCommandOptions o) {
  Result<campaign::Plan> baseline = campaign::LoadPlan(o.baseline);
  ThrowIfBad(baseline.status());
  std::string prior_source = "paper-like values (docs/models.md §10)";
  std::string noise_source = o.thrust_sd_given || o.torque_sd_given ? "options" : "default";
  if (!o.prior.empty()) {
    // A `sysid wing --json` file, or a `replay --json` one holding "wing".
    design::DesignSettings settings;
    std::ifstream in(o.prior);
    const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
    const bool replay = j.is_object() && j.contains("wing") && j["wing"].is_object();
    const std::string kind = replay ? "replay" : "wing";
    ThrowIfBad(design::ApplyIdentifiedJson(&settings, kind, o.prior));
    o.design.prior = settings.identified.models.lift_drag;
    prior_source = o.prior;
    // A replay measured the bench's noise: the default unless given.
    Result<std::optional<design::ExperimentNoise>> measured =
        design::NoiseFromReplayJson(j, o.prior);
    ThrowIfBad(measured.status());
    if (*measured) {
      if (!o.thrust_sd_given) o.design.noise.thrust_sd_N = (*measured)->thrust_sd_N;
      if (!o.torque_sd_given) o.design.noise.torque_sd_N_m = (*measured)->torque_sd_N_m;
      noise_source = o.prior + " (replay's ctcq residuals)";
    }
  }
  Result<std::vector<design::CandidateConfiguration>> base =
      design::BaselineConfigurations(*baseline, o.design);
  ThrowIfBad(base.status());
  Result<std::vector<design::CandidateConfiguration>> candidates =
      design::CandidateConfigurations(*baseline, o.design);
  ThrowIfBad(candidates.status());
  std::vector<int> all(base->size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  const design::PredictedDesign reference = design::PredictDesign(*base, all);
  if (!std::isfinite(reference.log_det_information)) {
    throw CommandError{fmt::format("{}: the baseline schedule does not identify the lift/drag set "
                                   "at the prior",
                                   o.baseline),
                       kExitNotIdentified};
  }
  Result<design::PredictedDesign> chosen =
      o.configs > 0 ? design::SelectDOptimal(*candidates, o.configs)
                    : design::SmallestDesignReaching(*candidates, reference.se);
  ThrowIfBad(chosen.status(), o.configs > 0 ? kExitBadInput : kExitNotIdentified);

  const std::string name =
      o.name.empty() ? std::filesystem::path(o.out).stem().string() : o.name;
  const std::string description = fmt::format(
      "D-optimal lift/drag campaign: {} configurations from {} candidates of {} (prior {})",
      chosen->chosen.size(), candidates->size(), baseline->name, prior_source);
  const std::string text = design::ExperimentPlanToml(*baseline, *candidates, *chosen,
                                                      name, description);
  // What `samara run` will read: refuse to write a plan it would refuse.
  Result<campaign::Plan> check = campaign::ParsePlan(text, o.out, ".");
  if (!check.ok()) {
    throw CommandError{"internal error: the written plan does not parse: " +
                           check.status().message(),
                       kExitBadInput};
  }
  WriteOutputOrThrow(o.out, text);

  fmt::print("prior: C_L0 {:.4f}, C_L1 {:.4f}, C_D0 {:.4f}, C_D1 {:.4f} ({})\n",
             o.design.prior.C_L0, o.design.prior.C_L1, o.design.prior.C_D0, o.design.prior.C_D1,
             prior_source);
  fmt::print("noise per {:.0f} s window: thrust {:.3g} mN, torque {:.3g} mN·m ({})\n",
             design::kNoiseWindowS, o.design.noise.thrust_sd_N * 1e3,
             o.design.noise.torque_sd_N_m * 1e3, noise_source);
  const char* kNames[] = {"C_L0", "C_L1", "C_D0", "C_D1"};
  std::vector<std::vector<std::string>> rows;
  for (int p = 0; p < 4; ++p) {
    rows.push_back({kNames[p], fmt::format("{:.5f}", reference.se[p]),
                    fmt::format("{:.5f}", chosen->se[p]),
                    fmt::format("{:.3f}", chosen->se[p] / reference.se[p])});
  }
  fmt::print("{}", FormatTextTable({"predicted SE", fmt::format("{} (baseline)", baseline->name),
                                    "D-optimal", "ratio"},
                                   rows, {false, true, true, true}));
  fmt::print("bench time: baseline {} configurations {:.1f} min, D-optimal {} configurations "
             "{:.1f} min ({:.3f})\n",
             reference.chosen.size(), reference.duration_s / 60.0, chosen->chosen.size(),
             chosen->duration_s / 60.0, chosen->duration_s / reference.duration_s);
  std::string list;
  for (int i : chosen->chosen) {
    list += fmt::format("{}{}@{}°", list.empty() ? "" : " ", (*candidates)[i].wing,
                        (*candidates)[i].beta_deg);
  }
  fmt::print("chosen: {}\nplan: {}\n", list, o.out);

  nlohmann::json j;
  j["baseline_plan"] = o.baseline;
  j["prior"] = {{"source", prior_source},
                {"C_L0", o.design.prior.C_L0},
                {"C_L1", o.design.prior.C_L1},
                {"C_D0", o.design.prior.C_D0},
                {"C_D1", o.design.prior.C_D1}};
  j["noise"] = {{"thrust_sd_N", o.design.noise.thrust_sd_N},
                {"torque_sd_N_m", o.design.noise.torque_sd_N_m},
                {"window_s", design::kNoiseWindowS},
                {"source", noise_source}};
  j["pitch_grid_deg"] = {o.design.pitch_min_deg, o.design.pitch_max_deg, o.design.pitch_step_deg};
  j["candidates"] = candidates->size();
  j["selection"] = o.configs > 0 ? "configs" : "reach_baseline";
  j["baseline"] = DesignJson(reference, *base);
  j["design"] = DesignJson(*chosen, *candidates);
  j["plan"] = o.out;
  WriteJsonOrThrow(o.json, j);
}

}  // namespace

void AddExperimentCommand(CLI::App& app) {
  auto o = std::make_shared<ExperimentCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "experiment",
      "choose a D-optimal wing campaign for the lift/drag set and write it as a plan");
  cmd->add_option("BASELINE", o->baseline,
                  "the campaign plan whose wings, geometry and schedule the design uses, and "
                  "whose SEs it is compared with (datasets/plans/wing_campaign.toml)")
      ->required();
  cmd->add_option("--prior", o->prior,
                  "prior lift/drag set: `samara sysid wing --json` or `samara replay --json` "
                  "(default: the paper-like values)");
  cmd->add_option("--configs", o->configs,
                  "configurations to choose (default: the fewest whose predicted SEs all reach "
                  "the baseline's)")
      ->check(CLI::Range(3, 10000));
  cmd->add_option("--out", o->out, "the plan to write (for `samara run`)")->required();
  cmd->add_option("--json", o->json, "write the prediction as JSON");
  cmd->add_option("--name", o->name, "the plan's campaign name (default: --out's stem)");
  cmd->add_option("--pitch-min", o->design.pitch_min_deg, "lowest candidate pitch, deg (0)");
  cmd->add_option("--pitch-max", o->design.pitch_max_deg, "highest candidate pitch, deg (50)");
  cmd->add_option("--pitch-step", o->design.pitch_step_deg, "candidate pitch step, deg (5)");
  cmd->add_option("--thrust-sd", o->design.noise.thrust_sd_N,
                  "thrust noise of one 20 s averaged point, N (0.5e-3, or a replay --prior's)");
  cmd->add_option("--torque-sd", o->design.noise.torque_sd_N_m,
                  "torque noise of one 20 s averaged point, N·m (0.02e-3, or a replay --prior's)");
  CLI::Option* thrust = cmd->get_option("--thrust-sd");
  CLI::Option* torque = cmd->get_option("--torque-sd");
  DeclareFiles(cmd, {"BASELINE", "--prior"}, {"--out", "--json"}).Run([o, thrust, torque] {
    o->thrust_sd_given = thrust->count() > 0;
    o->torque_sd_given = torque->count() > 0;
    RunExperiment(*o);
  });
}

}  // namespace samara::cli
