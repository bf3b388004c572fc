// Target standard errors for `samara run --until-se` (issue 9, item 5):
// the campaign is identified after every run (IncrementalReplay) and stops
// once every targeted parameter's SE is at or below its target.
//
// Targets name the identified set's parameters as the replay JSON does:
//   C_L0 C_L1 C_D0 C_D1    lift/drag (wing runs, Eq. 21)
//   k_d                    platform drag (tare runs, or a prop run's unpowered spins)
//   k_m R_m                motor constants (motor runs)
//   c1 c2                  propeller (prop runs)
//   c3 kappa_p             propeller, motor-driven (prop and motor runs)
// The SE compared is the one `samara replay` reports (with the shared bias
// knots' error and, for the propeller, the motor constants').
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "lib/common/status.h"
#include "lib/replay/pipeline.h"

namespace samara::replay {

struct SeTarget {
  std::string name;  // "C_L0", "k_d", …
  double se = 0.0;   // the target: finite, > 0, in the parameter's unit
};

// The parameters a target may name, in report order.
const std::vector<std::string>& SeTargetNames();

// "C_L0=5e-5,C_L1=8e-5" or the path of a file of the same: TOML
// (`C_L0 = 5e-5`, one a line) or, named *.json, a JSON object
// {"C_L0": 5e-5}. Unknown names, repeated names, values that are not
// finite and positive: kInvalidArgument naming the entry (file:line:column
// for TOML).
Result<std::vector<SeTarget>> ParseSeTargets(const std::string& arg);

// kInvalidArgument when a target names a parameter that runs of these
// kinds ("wing", "tare", "motor", "prop", "hil") cannot identify.
Status CheckSeTargetsReachable(const std::vector<SeTarget>& targets,
                               const std::set<std::string>& run_kinds);

struct SeProgress {
  SeTarget target;
  std::optional<double> se;  // nullopt: not identified yet
  bool reached() const { return se && *se <= target.se; }
};

// Each target's SE in a replay: nullopt when its fit did not run or did not
// identify, or its SE is not finite and positive.
std::vector<SeProgress> CheckSeTargets(const ReplayResult& replay,
                                       const std::vector<SeTarget>& targets);

// The live check: every complete run's log added and the whole campaign
// identified again after it.
class UntilSe {
 public:
  explicit UntilSe(std::vector<SeTarget> targets);

  // After run `run` (1-based) of `runs`: its log reduced and added, every
  // fit made again. A campaign too small to identify yet is no error.
  void AddRun(const ReplayInput& log, int run, int runs);

  bool all_reached() const;
  const std::vector<SeProgress>& progress() const { return progress_; }
  int runs_checked() const { return runs_checked_; }
  // "until-se after run 3 of 5: C_L0 4.57e-05 ≤ 5.00e-05 reached; C_D0 not
  // identified yet (target 2.00e-05)": one line for the console.
  std::string ProgressLine() const;
  // "until-se: every target standard error reached after run 9 of 29"
  std::string StopReason() const;
  // "C_D0 (2.31e-05 > 2.00e-05), C_D1 (not identified)": the targets not reached.
  std::string NotReached() const;
  // campaign.json "until_se" (see datasets/plans/README.md).
  nlohmann::json Json() const;
  // True when some targeted fit identified nothing at all by now.
  bool any_unidentified() const;

 private:
  std::vector<SeTarget> targets_;
  IncrementalReplay replay_;
  std::vector<SeProgress> progress_;
  // Each check's run (1-based) and SEs, for campaign.json "history".
  std::vector<std::pair<int, std::vector<SeProgress>>> history_;
  int runs_checked_ = 0, last_run_ = 0, runs_ = 0;
  std::string why_not_;  // why the last check identified nothing
};

}  // namespace samara::replay
