// samara model wing|prop — the forward models for what-if questions and
// cross-checks (CLI.md, "Forward models").
#include <algorithm>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "apps/samara/command_io.h"
#include "apps/samara/commands.h"
#include "apps/samara/exit_codes.h"
#include "apps/samara/json_output.h"
#include "apps/samara/sysid_cli_support.h"
#include "apps/samara/sysid_inputs.h"
#include "lib/common/csv_reader.h"
#include "lib/models/dc_motor.h"
#include "lib/models/lift_drag.h"
#include "lib/models/propeller.h"
#include "lib/models/revolving_wing.h"

namespace samara::cli {
namespace {

using nlohmann::json;

// ---------------------------------------------------------------- wing

struct ModelWingOptions {
  std::string geometry;
  std::string wing;
  double beta_deg = 0.0;
  std::optional<double> C_L0, C_L1, C_D0, C_D1;
  std::string lift_drag;  // a `sysid wing --json` file instead of the four flags
  bool extrapolate = false;
  double rho = models::kAirDensity20C;
  double omega = 0.0;  // 0: not given
  std::string json;
};

// The coefficients from --lift-drag (with the range of the data they were
// fitted to) or from the four flags.
models::LiftDragCoefficients<double> LiftDragOrThrow(const ModelWingOptions& options,
                                                     std::vector<sysid::QuantityRange>* range) {
  const bool any_flag = options.C_L0 || options.C_L1 || options.C_D0 || options.C_D1;
  const bool all_flags = options.C_L0 && options.C_L1 && options.C_D0 && options.C_D1;
  if (options.lift_drag.empty()) {
    if (!all_flags) {
      throw CommandError{"model wing: give the lift/drag coefficients: --lift-drag wing.json "
                         "(what `samara sysid wing --json` wrote), or all of --cl0, --cl1, "
                         "--cd0, --cd1",
                         kExitUsage};
    }
    return {*options.C_L0, *options.C_L1, *options.C_D0, *options.C_D1};
  }
  if (any_flag) {
    throw CommandError{"model wing: --lift-drag and --cl0/--cl1/--cd0/--cd1 both give the "
                       "coefficients; give one of them",
                       kExitUsage};
  }
  const LiftDragModelFile file = ValueOrThrow(
      LiftDragModelFromJson(ValueOrThrow(ReadJsonObject(options.lift_drag)), options.lift_drag));
  if (!file.identified) {
    throw CommandError{fmt::format("{}: the lift/drag fit did not identify (converged: false); "
                                   "its coefficients are not a model",
                                   options.lift_drag)};
  }
  *range = file.data_range;
  return file.coefficients;
}

void RunModelWing(const ModelWingOptions& options) {
  const CsvTable table = ReadCsvOrThrow(options.geometry);
  const std::vector<LoadedWing> wings = ValueOrThrow(LoadWingGeometries(table));
  const LoadedWing* wing = nullptr;
  for (const LoadedWing& w : wings) {
    if (w.geometry.name() == options.wing) wing = &w;
  }
  if (wing == nullptr) {
    throw CommandError{fmt::format("{}: no wing '{}' (found: {})", options.geometry, options.wing,
                                   WingNames(wings))};
  }
  const models::RevolvingWingModel model =
      ValueOrThrow(models::RevolvingWingModel::Create(wing->geometry));
  std::vector<sysid::QuantityRange> range;
  const models::LiftDragCoefficients<double> coeffs = LiftDragOrThrow(options, &range);
  const models::WingPrediction prediction =
      model.Predict(coeffs, DegToRad(options.beta_deg), options.rho);
  // C_L(α), C_D(α) are known where the fit saw α: the pitch and every
  // loaded station's angle of attack are checked against its range.
  ExtrapolationCheck extrapolation(range, options.lift_drag);
  extrapolation.Check("beta_deg", options.beta_deg);
  double alpha_min = std::numeric_limits<double>::infinity(), alpha_max = -alpha_min;
  for (const models::WingStation& s : prediction.stations) {
    if (!s.loaded) continue;
    alpha_min = std::min(alpha_min, RadToDeg(s.alpha_rad));
    alpha_max = std::max(alpha_max, RadToDeg(s.alpha_rad));
  }
  if (alpha_min <= alpha_max) {
    extrapolation.Check("alpha_deg", alpha_min);
    extrapolation.Check("alpha_deg", alpha_max);
  }

  json out;
  out["command"] = "model wing";
  out["geometry"] = options.geometry;
  out["wing"] = options.wing;
  out["beta_deg"] = options.beta_deg;
  out["rho"] = options.rho;
  if (!options.lift_drag.empty()) out["lift_drag"] = options.lift_drag;
  out["C_L0"] = coeffs.C_L0;
  out["C_L1"] = coeffs.C_L1;
  out["C_D0"] = coeffs.C_D0;
  out["C_D1"] = coeffs.C_D1;
  out["C_T"] = prediction.C_T;
  out["C_Q"] = prediction.C_Q;
  out["aspect_ratio"] = wing->geometry.AspectRatio();
  out["area"] = wing->geometry.AreaM2();
  out["r_root"] = wing->geometry.r_root_m();
  out["r_tip"] = wing->geometry.r_tip_m();
  json r = json::array(), alpha = json::array(), phi = json::array(), chord = json::array(),
       loaded = json::array();
  for (const models::WingStation& s : prediction.stations) {
    r.push_back(s.r_m);
    alpha.push_back(RadToDeg(s.alpha_rad));
    phi.push_back(RadToDeg(s.phi_rad));
    chord.push_back(s.chord_m);
    loaded.push_back(s.loaded);
  }
  out["r"] = std::move(r);
  out["alpha_deg"] = std::move(alpha);
  out["phi_deg"] = std::move(phi);
  out["chord"] = std::move(chord);
  out["loaded"] = std::move(loaded);
  extrapolation.Finish(options.extrapolate, &out);
  if (options.omega > 0.0) {
    out["omega"] = options.omega;
    out["thrust"] = prediction.C_T * options.omega * options.omega;
    out["torque"] = prediction.C_Q * options.omega * options.omega;
  }

  fmt::print("samara model wing: wing {} of {} ({} stations, AR {:.2f}), beta = {} deg, "
             "rho = {} kg/m³\n",
             options.wing, options.geometry, model.stations(), wing->geometry.AspectRatio(),
             options.beta_deg, options.rho);
  fmt::print("  C_L = {} + {} sin 2a, C_D = {} + {} (1 - cos 2a){}\n", FormatValue(coeffs.C_L0),
             FormatValue(coeffs.C_L1), FormatValue(coeffs.C_D0), FormatValue(coeffs.C_D1),
             options.lift_drag.empty() ? "" : " (from " + options.lift_drag + ")");
  fmt::print("  C_T = {} N·s²\n  C_Q = {} N·m·s²\n", FormatValue(prediction.C_T),
             FormatValue(prediction.C_Q));
  if (options.omega > 0.0) {
    fmt::print("  at Omega = {} rad/s: thrust {} N, torque {} N·m\n", options.omega,
               FormatValue(prediction.C_T * options.omega * options.omega),
               FormatValue(prediction.C_Q * options.omega * options.omega));
  }
  // About ten stations of the α(r) profile; the JSON has all of them.
  std::vector<std::vector<std::string>> rows;
  const std::size_t n = prediction.stations.size();
  const std::size_t step = n > 10 ? (n + 9) / 10 : 1;
  for (std::size_t k = 0; k < n; k += step) {
    const models::WingStation& s = prediction.stations[k];
    rows.push_back({fmt::format("{:.4f}", s.r_m), fmt::format("{:.4f}", s.chord_m),
                    s.loaded ? fmt::format("{:.2f}", RadToDeg(s.alpha_rad)) : "unloaded",
                    s.loaded ? fmt::format("{:.2f}", RadToDeg(s.phi_rad)) : "-"});
  }
  fmt::print("{}", FormatTextTable({"r (m)", "chord (m)", "alpha (deg)", "phi (deg)"}, rows,
                                   {true, true, true, true}));
  FinishFit(std::move(out), sysid::Identification{}, options.json, options.geometry);
}

void SetupModelWing(CLI::App& model) {
  auto options = std::make_shared<ModelWingOptions>();
  CLI::App* cmd = model.add_subcommand(
      "wing", "C_T, C_Q and the alpha(r) profile of a wing pair for given lift/drag coefficients");
  cmd->add_option("--geometry", options->geometry, "CSV with wing,r,chord (m), root to tip")
      ->required();
  cmd->add_option("--wing", options->wing, "which wing of the geometry file")->required();
  cmd->add_option("--beta-deg", options->beta_deg, "pitch angle, degrees")
      ->required()
      ->check(OpenInterval(-90.0, 90.0));
  cmd->add_option("--lift-drag", options->lift_drag,
                  "the JSON `samara sysid wing --json` wrote: its coefficients, and the range of "
                  "pitch and angle of attack they were fitted to (checked)");
  cmd->add_option("--cl0", options->C_L0, "C_L0 (without --lift-drag)")->check(PlausibleNumber(ranges::kLiftDrag));
  cmd->add_option("--cl1", options->C_L1, "C_L1 (without --lift-drag)")->check(PlausibleNumber(ranges::kLiftDrag));
  cmd->add_option("--cd0", options->C_D0, "C_D0 (without --lift-drag)")->check(PlausibleNumber(ranges::kLiftDrag));
  cmd->add_option("--cd1", options->C_D1, "C_D1 (without --lift-drag)")->check(PlausibleNumber(ranges::kLiftDrag));
  cmd->add_flag("--extrapolate", options->extrapolate,
                "compute even far outside the data --lift-drag was fitted to (README, "
                "\"Extrapolation\")");
  cmd->add_option("--rho", options->rho, "air density, kg/m³")
      ->check(PositiveFiniteNumber())
      ->check(PlausibleNumber(ranges::kAirDensity))
      ->capture_default_str();
  cmd->add_option("--omega", options->omega,
                  "also give thrust and torque at this revolving speed, rad/s")
      ->check(PositiveFiniteNumber())
      ->check(PlausibleNumber(ranges::kOmega));
  cmd->add_option("--json", options->json, "write the results as JSON");
  DeclareFiles(cmd, {"--geometry", "--lift-drag"}, {"--json"}).Run([options] { RunModelWing(*options); });
}

// ---------------------------------------------------------------- prop

struct ModelPropOptions {
  std::string prop;
  std::string motor;
  double u_m = 0.0;
  double v_s = 0.0;
  bool extrapolate = false;
  std::string json;
};

void RunModelProp(const ModelPropOptions& options) {
  PropellerModelFile file =
      ValueOrThrow(PropellerModelFromJson(ValueOrThrow(ReadJsonObject(options.prop)), options.prop));
  if (!options.motor.empty()) {
    file.motor =
        ValueOrThrow(MotorFromJson(ValueOrThrow(ReadJsonObject(options.motor)), options.motor));
  }
  if (!file.motor) {
    throw CommandError{fmt::format(
        "{}: missing key 'k_m' (the propeller was fitted without a motor; pass --motor "
        "motor.json, or fit it with `samara sysid prop --motor`)",
        options.prop)};
  }
  if (!file.identified) {
    throw CommandError{fmt::format("{}: the propeller fit did not identify (converged: false); "
                                   "its coefficients are not a model",
                                   options.prop)};
  }
  ExtrapolationCheck extrapolation(file.data_range, options.prop);
  extrapolation.Check("u_m", options.u_m);
  extrapolation.Check("v_s", options.v_s);
  Result<models::MotorPropellerState<double>> state = models::SolveMotorPropeller(
      *file.motor, file.coefficients, file.spec, options.u_m, options.v_s);
  ThrowIfError(WithSource(state.status(),
                          fmt::format("{} at u_m = {} V, v_s = {} m/s", options.prop,
                                      options.u_m, options.v_s)));

  json out;
  out["command"] = "model prop";
  out["prop"] = options.prop;
  out["u_m"] = options.u_m;
  out["v_s"] = options.v_s;
  out["thrust"] = state->thrust_N;
  out["omega"] = state->omega_rad_per_s;
  out["current"] = state->current_A;
  out["power"] = state->power_W;
  out["torque"] = state->torque_N_m;
  out["k_m"] = file.motor->k_m_V_s_per_rad;
  out["R_m"] = file.motor->R_m_ohm;
  out["radius"] = file.spec.radius_m;
  out["rho"] = file.spec.rho_kg_per_m3;
  // The outputs the fit saw too: ω (measured or modelled) and thrust.
  extrapolation.Check("omega", state->omega_rad_per_s);
  extrapolation.Check("thrust", state->thrust_N);
  extrapolation.Finish(options.extrapolate, &out);

  fmt::print("samara model prop: {} at u_m = {} V, v_s = {} m/s\n", options.prop, options.u_m,
             options.v_s);
  fmt::print("{}", FormatTextTable({"quantity", "value", "unit"},
                                   {{"thrust", FormatValue(state->thrust_N), "N"},
                                    {"omega", FormatValue(state->omega_rad_per_s), "rad/s"},
                                    {"current", FormatValue(state->current_A), "A"},
                                    {"power", FormatValue(state->power_W), "W"},
                                    {"torque", FormatValue(state->torque_N_m), "N·m"}},
                                   {false, true, false}));
  FinishFit(std::move(out), sysid::Identification{}, options.json, options.prop);
}

void SetupModelProp(CLI::App& model) {
  auto options = std::make_shared<ModelPropOptions>();
  CLI::App* cmd = model.add_subcommand(
      "prop", "steady state of the motor-driven propeller: thrust, omega, current, power");
  cmd->add_option("--prop", options->prop, "propeller JSON written by `samara sysid prop --json`")
      ->required();
  cmd->add_option("--motor", options->motor,
                  "motor JSON (`samara sysid motor --json`); overrides k_m, R_m of --prop");
  cmd->add_option("--u-m", options->u_m, "supply voltage, V")
      ->required()
      ->check(PositiveFiniteNumber())
      ->check(PlausibleNumber(ranges::kVoltage));
  cmd->add_option("--v-s", options->v_s, "axial free-stream speed, m/s")
      ->required()
      ->check(NonNegativeFiniteNumber())
      ->check(PlausibleNumber(ranges::kFreeStream));
  cmd->add_flag("--extrapolate", options->extrapolate,
                "compute even far outside the data the propeller was fitted to (README, "
                "\"Extrapolation\")");
  cmd->add_option("--json", options->json, "write the results as JSON");
  DeclareFiles(cmd, {"--prop", "--motor"}, {"--json"}).Run([options] { RunModelProp(*options); });
}

}  // namespace

void AddModelCommands(CLI::App& app) {
  CLI::App* model = app.add_subcommand(
      "model", "forward models: predict from known parameters (what-if and cross-checks)");
  model->require_subcommand(1);
  SetupModelWing(*model);
  SetupModelProp(*model);
}

}  // namespace samara::cli
