// samara model wing|prop — the forward models for what-if questions and
// cross-checks (docs/cli.md, "Forward models").
#include <algorithm>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "apps/samara/command_spec.h"
#include "apps/samara/commands.h"
#include "apps/samara/exit_codes.h"
#include "apps/samara/sysid_cli_support.h"
#include "lib/inputs/model_files.h"
#include "lib/inputs/wing_geometry.h"
#include "lib/models/dc_motor.h"
#include "lib/models/lift_drag.h"
#include "lib/models/propeller.h"
#include "lib/models/revolving_wing.h"

namespace samara::cli {
namespace {

using nlohmann::json;
namespace ranges = inputs::ranges;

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
  const inputs::LiftDragModelFile file = ValueOrThrow(inputs::LoadLiftDragModel(options.lift_drag));
  if (!file.identified) {
    throw CommandError{fmt::format("{}: the lift/drag fit did not identify (converged: false); "
                                   "its coefficients are not a model",
                                   options.lift_drag)};
  }
  *range = file.data_range;
  return file.coefficients;
}

void RunModelWing(const ModelWingOptions& options) {
  const inputs::WingGeometryTable wings = ValueOrThrow(inputs::LoadWingGeometry(options.geometry));
  const inputs::LoadedWing* wing = wings.Find(options.wing);
  if (wing == nullptr) {
    throw CommandError{fmt::format("{}: no wing '{}' (found: {})", options.geometry, options.wing,
                                   wings.Names())};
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
  auto o = std::make_shared<ModelWingOptions>();
  CommandSpec cmd(model, "wing",
                  "C_T, C_Q and the alpha(r) profile of a wing pair for given lift/drag "
                  "coefficients");
  cmd.Input("--geometry", &o->geometry, "CSV with wing,r,chord (m), root to tip");
  cmd.app()->add_option("--wing", o->wing, "which wing of the geometry file")->required();
  cmd.app()
      ->add_option("--beta-deg", o->beta_deg, "pitch angle, degrees")
      ->required()
      ->check(OpenInterval(-90.0, 90.0));
  cmd.OptionalInput("--lift-drag", &o->lift_drag,
                    "the JSON `samara sysid wing --json` wrote: its coefficients, and the range "
                    "of pitch and angle of attack they were fitted to (checked)");
  cmd.Quantity("--cl0", &o->C_L0, "C_L0 (without --lift-drag)", Sign::kAny, ranges::kLiftDrag);
  cmd.Quantity("--cl1", &o->C_L1, "C_L1 (without --lift-drag)", Sign::kAny, ranges::kLiftDrag);
  cmd.Quantity("--cd0", &o->C_D0, "C_D0 (without --lift-drag)", Sign::kAny, ranges::kLiftDrag);
  cmd.Quantity("--cd1", &o->C_D1, "C_D1 (without --lift-drag)", Sign::kAny, ranges::kLiftDrag);
  cmd.app()->add_flag("--extrapolate", o->extrapolate,
                      "compute even far outside the data --lift-drag was fitted to (README, "
                      "\"Extrapolation\")");
  cmd.AirDensity(&o->rho);
  cmd.Quantity("--omega", &o->omega, "also give thrust and torque at this revolving speed, rad/s",
               Sign::kPositive, ranges::kOmega);
  cmd.Json(&o->json);
  cmd.Run([o] { RunModelWing(*o); });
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
  inputs::PropellerModelFile file = ValueOrThrow(inputs::LoadPropellerModel(options.prop));
  if (!options.motor.empty()) file.motor = ValueOrThrow(inputs::LoadMotorModel(options.motor));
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
  auto o = std::make_shared<ModelPropOptions>();
  CommandSpec cmd(model, "prop",
                  "steady state of the motor-driven propeller: thrust, omega, current, power");
  cmd.Input("--prop", &o->prop, "propeller JSON written by `samara sysid prop --json`");
  cmd.OptionalInput("--motor", &o->motor,
                    "motor JSON (`samara sysid motor --json`); overrides k_m, R_m of --prop");
  cmd.Quantity("--u-m", &o->u_m, "supply voltage, V", Sign::kPositive, ranges::kVoltage)
      ->required();
  cmd.Quantity("--v-s", &o->v_s, "axial free-stream speed, m/s", Sign::kNonNegative,
               ranges::kFreeStream)
      ->required();
  cmd.app()->add_flag("--extrapolate", o->extrapolate,
                      "compute even far outside the data the propeller was fitted to (README, "
                      "\"Extrapolation\")");
  cmd.Json(&o->json);
  cmd.Run([o] { RunModelProp(*o); });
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
