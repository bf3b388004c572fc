// Figures for the identification core. Run:
//   sysid_benchmark --benchmark_counters_tabular=true
// Counters: `objective` is the value each method reached (Eq. 21 for the
// wing, the weighted SSR for the propeller).
#include <benchmark/benchmark.h>

#include "lib/models/revolving_wing.h"
#include "lib/sysid/lift_drag_fit.h"
#include "lib/sysid/propeller_fit.h"
#include "test/support/synthetic_bench.h"

namespace samara {
namespace {

// 29 configurations, 2 % scatter (synthetic_bench.h seed 21).
void BM_LiftDragFit(benchmark::State& state) {
  const auto wings = testing::PaperLikeWings();
  const auto configs = testing::ToSysid(testing::SyntheticWingCoefficients(21));
  sysid::LiftDragFitOptions options;
  options.method = state.range(0) == 0 ? sysid::LiftDragMethod::kCeres : sysid::LiftDragMethod::kNelderMead;
  double objective = 0.0;
  for (auto _ : state) {
    auto fit = sysid::FitLiftDragCoefficients(configs, wings, options);
    if (!fit.ok()) state.SkipWithError(fit.status().ToString().c_str());
    objective = fit->objective;
  }
  state.SetLabel(state.range(0) == 0 ? "ceres" : "nelder-mead");
  state.counters["objective"] = objective;
}
BENCHMARK(BM_LiftDragFit)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// The per-geometry station-count search, once per wing per process.
void BM_ConvergedNodesPerPanel(benchmark::State& state) {
  const auto wings = testing::PaperLikeWings();
  for (auto _ : state) {
    int total = 0;
    for (const auto& w : wings) total += models::ConvergedNodesPerPanel(w);
    benchmark::DoNotOptimize(total);
  }
  state.SetLabel("all six wings");
}
BENCHMARK(BM_ConvergedNodesPerPanel)->Unit(benchmark::kMillisecond);

// One C_T/C_Q evaluation (tapered two-panel wing w2, 25°), double and with
// the 4-parameter Jet the fit uses.
void BM_WingCoefficients(benchmark::State& state) {
  const auto wings = testing::PaperLikeWings();
  const auto model = *models::RevolvingWingModel::Create(wings[1]);
  const auto k = testing::PaperLiftDrag();
  for (auto _ : state) {
    benchmark::DoNotOptimize(model.Coefficients(k, 25 * 3.14159265358979 / 180));
  }
  state.counters["stations"] = model.stations();
}
BENCHMARK(BM_WingCoefficients);

void BM_WingCoefficientsJet(benchmark::State& state) {
  using J = ceres::Jet<double, 4>;
  const auto wings = testing::PaperLikeWings();
  const auto model = *models::RevolvingWingModel::Create(wings[1]);
  const models::LiftDragCoefficients<J> k{J(0.1, 0), J(1.7, 1), J(0.0437, 2), J(1.106, 3)};
  for (auto _ : state) {
    benchmark::DoNotOptimize(model.Coefficients(k, 25 * 3.14159265358979 / 180));
  }
  state.counters["stations"] = model.stations();
}
BENCHMARK(BM_WingCoefficientsJet);

// 95 motor-driven points (seed 7), thrust only (arg1 = 0) or thrust + ω.
void BM_MotorPropellerFit(benchmark::State& state) {
  const auto pts = testing::ToSysid(testing::SyntheticPropRows(7), state.range(1) == 1);
  sysid::PropellerFitOptions options;
  options.spec = testing::PaperPropellerSpec();
  options.method = state.range(0) == 0 ? sysid::PropellerMethod::kCeres : sysid::PropellerMethod::kNelderMead;
  double objective = 0.0;
  for (auto _ : state) {
    auto fit = sysid::FitMotorPropeller(pts, testing::PaperMotor(), options);
    if (!fit.ok()) state.SkipWithError(fit.status().ToString().c_str());
    objective = fit->objective;
  }
  state.SetLabel(std::string(state.range(0) == 0 ? "ceres" : "nelder-mead") +
                 (state.range(1) == 1 ? " thrust+omega" : " thrust"));
  state.counters["objective"] = objective;
}
BENCHMARK(BM_MotorPropellerFit)->Args({0, 0})->Args({1, 0})->Args({0, 1})->Args({1, 1})->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace samara
