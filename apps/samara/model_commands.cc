// samara model wing|prop — the forward models for what-if questions and
// cross-checks (CLI.md, "Forward models").
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "apps/samara/command_io.h"
#include "apps/samara/commands.h"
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
  double C_L0 = 0.0, C_L1 = 0.0, C_D0 = 0.0, C_D1 = 0.0;
  double rho = models::kAirDensity20C;
  double omega = 0.0;  // 0: not given
  std::string json;
};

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
  const models::LiftDragCoefficients<double> coeffs{options.C_L0, options.C_L1, options.C_D0,
                                                    options.C_D1};
  const models::WingPrediction prediction =
      model.Predict(coeffs, DegToRad(options.beta_deg), options.rho);

  json out;
  out["command"] = "model wing";
  out["geometry"] = options.geometry;
  out["wing"] = options.wing;
  out["beta_deg"] = options.beta_deg;
  out["rho"] = options.rho;
  out["C_L0"] = options.C_L0;
  out["C_L1"] = options.C_L1;
  out["C_D0"] = options.C_D0;
  out["C_D1"] = options.C_D1;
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
  if (options.omega > 0.0) {
    out["omega"] = options.omega;
    out["thrust"] = prediction.C_T * options.omega * options.omega;
    out["torque"] = prediction.C_Q * options.omega * options.omega;
  }

  fmt::print("samara model wing: wing {} of {} ({} stations, AR {:.2f}), beta = {} deg, "
             "rho = {} kg/m³\n",
             options.wing, options.geometry, model.stations(), wing->geometry.AspectRatio(),
             options.beta_deg, options.rho);
  fmt::print("  C_L = {} + {} sin 2a, C_D = {} + {} (1 - cos 2a)\n", options.C_L0, options.C_L1,
             options.C_D0, options.C_D1);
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
  WriteJsonOrThrow(options.json, out);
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
  cmd->add_option("--cl0", options->C_L0, "C_L0")->required()->check(FiniteNumber());
  cmd->add_option("--cl1", options->C_L1, "C_L1")->required()->check(FiniteNumber());
  cmd->add_option("--cd0", options->C_D0, "C_D0")->required()->check(FiniteNumber());
  cmd->add_option("--cd1", options->C_D1, "C_D1")->required()->check(FiniteNumber());
  cmd->add_option("--rho", options->rho, "air density, kg/m³")
      ->check(PositiveFiniteNumber())
      ->capture_default_str();
  cmd->add_option("--omega", options->omega,
                  "also give thrust and torque at this revolving speed, rad/s")
      ->check(PositiveFiniteNumber());
  cmd->add_option("--json", options->json, "write the results as JSON");
  DeclareFiles(cmd, {"--geometry"}, {"--json"}).Run([options] { RunModelWing(*options); });
}

// ---------------------------------------------------------------- prop

struct ModelPropOptions {
  std::string prop;
  std::string motor;
  double u_m = 0.0;
  double v_s = 0.0;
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

  fmt::print("samara model prop: {} at u_m = {} V, v_s = {} m/s\n", options.prop, options.u_m,
             options.v_s);
  fmt::print("{}", FormatTextTable({"quantity", "value", "unit"},
                                   {{"thrust", FormatValue(state->thrust_N), "N"},
                                    {"omega", FormatValue(state->omega_rad_per_s), "rad/s"},
                                    {"current", FormatValue(state->current_A), "A"},
                                    {"power", FormatValue(state->power_W), "W"},
                                    {"torque", FormatValue(state->torque_N_m), "N·m"}},
                                   {false, true, false}));
  WriteJsonOrThrow(options.json, out);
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
      ->check(PositiveFiniteNumber());
  cmd->add_option("--v-s", options->v_s, "axial free-stream speed, m/s")
      ->required()
      ->check(NonNegativeFiniteNumber());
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
