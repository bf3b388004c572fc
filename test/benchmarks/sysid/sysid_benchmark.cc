// Figures for the identification core. Run:
//   sysid_benchmark --benchmark_counters_tabular=true
// Counters: `objective` is the value each method reached (Eq. 21 for the
// wing, the weighted SSR for the propeller). The random-problem cases use
// test/lib/sysid/coverage.h RandomWingProblem (six random wings, 29
// configurations, the example dataset's noise through the ctcq fit), the
// problem chosen by the argument's seed; BM_SysidWingProcess times the
// whole `samara sysid wing` process on the same problems written as CSV
// (compare_scipy.py times the scipy reference against it).
#include <benchmark/benchmark.h>

#include <fcntl.h>
#include <spawn.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <numbers>

#include <fmt/format.h>

#include "lib/common/csv_writer.h"
#include "lib/models/revolving_wing.h"
#include "lib/sysid/lift_drag_fit.h"
#include "lib/sysid/propeller_fit.h"
#include "test/lib/sysid/coverage.h"
#include "test/support/synthetic_bench.h"

extern char** environ;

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

std::vector<sysid::WingConfiguration> ConfigsOf(const sysid::coverage::WingProblem& p) {
  std::vector<sysid::WingConfiguration> configs;
  for (const auto& c : p.ctcq) {
    configs.push_back({c.config, c.wing, c.pitch_rad, c.fit.C_T.value, c.fit.C_Q.value,
                       c.fit.C_T.se, c.fit.C_Q.se});
  }
  return configs;
}

// One random problem per argument (seed 5000 + arg), in process, threads
// as the second argument (1 or 2).
void BM_LiftDragFitRandom(benchmark::State& state) {
  const auto problem = sysid::coverage::RandomWingProblem(5000 + state.range(0));
  const auto configs = ConfigsOf(problem);
  sysid::LiftDragFitOptions options;
  options.threads = static_cast<int>(state.range(1));
  double objective = 0.0;
  for (auto _ : state) {
    auto fit = sysid::FitLiftDragCoefficients(configs, problem.wings, options);
    if (!fit.ok()) state.SkipWithError(fit.status().ToString().c_str());
    objective = fit->objective;
  }
  state.counters["objective"] = objective;
}
BENCHMARK(BM_LiftDragFitRandom)
    ->ArgsProduct({{0, 1, 2, 3, 4}, {1, 2}})
    ->Unit(benchmark::kMillisecond);

// The whole `samara sysid wing` process (start-up included) on random
// problem `arg` written as coeffs.csv (with C_T_se, C_Q_se) and geometry.csv.
void BM_SysidWingProcess(benchmark::State& state) {
  const auto problem = sysid::coverage::RandomWingProblem(5000 + state.range(0));
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / fmt::format("samara_bench_wing_{}_{}", getpid(), state.range(0));
  std::filesystem::create_directories(dir);
  CsvWriter geometry({"wing", "r", "chord"});
  for (const auto& g : problem.wings) {
    for (std::size_t i = 0; i < g.r_m().size(); ++i) {
      geometry.Add(g.name()).Add(g.r_m()[i], 7).Add(g.chord_m()[i], 7);
      geometry.EndRow();
    }
  }
  CsvWriter coeffs({"config", "wing", "beta_deg", "C_T", "C_T_se", "C_Q", "C_Q_se"});
  for (const auto& c : problem.ctcq) {
    coeffs.Add(c.config).Add(c.wing).Add(c.pitch_rad * 180.0 / std::numbers::pi, 7);
    coeffs.Add(c.fit.C_T.value, 7).Add(c.fit.C_T.se, 7).Add(c.fit.C_Q.value, 7).Add(c.fit.C_Q.se, 7);
    coeffs.EndRow();
  }
  const std::string g_path = (dir / "geometry.csv").string(), c_path = (dir / "coeffs.csv").string();
  if (!geometry.WriteFile(g_path).ok() || !coeffs.WriteFile(c_path).ok()) {
    state.SkipWithError("cannot write the problem files");
    return;
  }
  std::vector<std::string> args = {SAMARA_CLI_PATH, "sysid", "wing", "--coeffs", c_path,
                                   "--geometry", g_path};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  for (auto _ : state) {
    pid_t pid = 0;
    if (posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ) != 0) {
      state.SkipWithError("posix_spawn failed");
      break;
    }
    int status = 0;
    while (waitpid(pid, &status, 0) < 0) {
    }
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      state.SkipWithError("samara sysid wing failed");
      break;
    }
  }
  posix_spawn_file_actions_destroy(&actions);
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_SysidWingProcess)
    ->DenseRange(0, 4)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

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
