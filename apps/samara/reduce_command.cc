// samara reduce LOG --out POINTS.csv: the averaged operating points of a
// recorded run (docs/models.md §2, §4–§7), one row per MEASURE window, in the
// columns the `samara sysid` command of the run's kind reads (ctcq, tare,
// motor, prop; HIL trials as `samara hil` reports them). Reading and
// reduction are lib/replay's, the same code the campaign runner and
// `samara replay` use.
#include <fmt/format.h>

#include <cstdio>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "apps/samara/command_io.h"
#include "apps/samara/commands.h"
#include "apps/samara/exit_codes.h"
#include "lib/replay/log_reduction.h"
#include "lib/replay/recorded_run.h"
#include "lib/replay/reduction_report.h"

namespace samara::cli {
namespace {

struct ReduceOptions {
  std::string log_path;
  std::string out_path;
  std::string json_path;
  std::string tare_out_path;
  std::optional<std::string> kind;
  std::optional<double> arm_m;
  std::optional<std::string> thrust_axis;
  std::optional<double> thrust_sign;
  std::optional<double> torque_sign;
  std::optional<double> r_m;
  std::optional<double> k_d;
  double discard_s = 0.0;
};

constexpr size_t kMaxWarnings = 40;

void RunReduce(const ReduceOptions& opt) {
  auto log = replay::ReadRecordedLog(opt.log_path);
  if (!log.ok()) throw CommandError{log.status().message(), kExitBadInput};

  replay::ReduceOptions ropt;
  ropt.kind = opt.kind;
  ropt.arm_m = opt.arm_m;
  if (opt.thrust_axis) {
    auto axis = reduction::ParseWrenchAxis(*opt.thrust_axis);
    if (!axis.ok()) throw CommandError{axis.status().message(), kExitUsage};
    ropt.thrust_axis = *axis;
  }
  ropt.thrust_sign = opt.thrust_sign;
  ropt.torque_sign = opt.torque_sign;
  ropt.propeller_arm_m = opt.r_m;
  ropt.k_d_N_m_s2 = opt.k_d;
  ropt.windows.discard_s = opt.discard_s;
  auto reduced = replay::ReduceRecordedLog(*log, ropt);
  if (!reduced.ok()) throw CommandError{reduced.status().message(), kExitBadInput};

  std::vector<std::string> warnings = replay::Warnings(*log, *reduced);
  for (size_t i = 0; i < warnings.size() && i < kMaxWarnings; ++i) {
    std::fprintf(stderr, "samara reduce: warning: %s\n", warnings[i].c_str());
  }
  if (warnings.size() > kMaxWarnings) {
    std::fprintf(stderr, "samara reduce: warning: … and %zu more (see --json)\n",
                 warnings.size() - kMaxWarnings);
  }
  if (reduced->complete == 0)
    throw CommandError{replay::DescribeNoData(*log, *reduced), kExitNoData};
  if (reduced->PointCount(reduced->kind) == 0) {
    throw CommandError{fmt::format("{}: no {} points: {}", opt.log_path, reduced->kind,
                                   replay::DescribeNoData(*log, *reduced)),
                       kExitNoData};
  }

  WriteOutputOrThrow(opt.out_path, replay::PointsCsv(*log, *reduced, reduced->kind).text());
  if (!opt.tare_out_path.empty()) {
    if (reduced->PointCount("tare") == 0) {
      std::fprintf(
          stderr,
          "samara reduce: warning: --tare-out: the log has no tare windows; %s not written\n",
          opt.tare_out_path.c_str());
    } else {
      WriteOutputOrThrow(opt.tare_out_path, replay::PointsCsv(*log, *reduced, "tare").text());
    }
  }
  std::fputs(replay::SummaryText(*log, *reduced).c_str(), stdout);
  if (!opt.json_path.empty())
    WriteOutputOrThrow(opt.json_path, replay::ReductionJson(*log, *reduced).dump(2) + "\n");
}

}  // namespace

void AddReduceCommand(CLI::App& app) {
  auto opt = std::make_shared<ReduceOptions>();
  CLI::App* cmd = app.add_subcommand("reduce",
                                     "Average each MEASURE window of a recorded run into an "
                                     "operating point, in the columns of the "
                                     "`samara sysid` command of the run's kind");
  cmd->add_option("log", opt->log_path, "LCM event log (samara log, samara run or lcm-logger)")
      ->required();
  cmd->add_option("--out", opt->out_path, "points CSV to write")->required();
  cmd->add_option("--json", opt->json_path,
                  "also write points, windows, bias drift and what was skipped as JSON");
  cmd->add_option("--kind", opt->kind,
                  "reduce every run as this kind (default: the markers' kind; wing for logs "
                  "that predate it)")
      ->check(CLI::IsMember({"wing", "tare", "motor", "prop", "hil"}));
  cmd->add_option("--tare-out", opt->tare_out_path,
                  "also write the tare points (omega,torque) of a prop log");
  cmd->add_option("--arm", opt->arm_m, "load-cell arm [m] (default: from the rig file in the log)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--thrust-axis", opt->thrust_axis, "cell axis that reads thrust × arm: Tx or Ty")
      ->check(CLI::IsMember({"Tx", "Ty", "tx", "ty"}));
  cmd->add_option("--thrust-sign", opt->thrust_sign, "+1 or -1")->check(CLI::IsMember({-1.0, 1.0}));
  cmd->add_option("--torque-sign", opt->torque_sign, "+1 or -1 (multiplies Tz)")
      ->check(CLI::IsMember({-1.0, 1.0}));
  cmd->add_option("--r-m", opt->r_m,
                  "propellers' radius on the turntable [m] (default: from the rig file)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--k-d", opt->k_d,
                  "platform drag k_d [N·m·s²] for a prop run (default: fitted to the log's "
                  "tare windows)");
  cmd->add_option("--discard-s", opt->discard_s, "seconds dropped at the start of each window")
      ->check(CLI::NonNegativeNumber);
  DeclareFiles(cmd, {"log"}, {"--out", "--json", "--tare-out"}).Run([opt] { RunReduce(*opt); });
}

}  // namespace samara::cli
