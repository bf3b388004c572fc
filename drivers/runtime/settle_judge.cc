#include "drivers/runtime/settle_judge.h"

namespace samara::runtime {

// Settling from the data is lib/reduction's SettleDetector (issue 6, item
// 2); until it is part of the build, every SETTLE lasts its settle_s and the
// MEASURE markers say so (SETTLED_FIXED).
bool SettleDetectionAvailable() { return false; }

std::unique_ptr<SettleJudge> MakeSettleJudge(const Experiment& experiment, const RigFile& rig,
                                             std::string* note) {
  (void)rig;
  if (experiment.settle.detect && note != nullptr) {
    *note = "settling from the data is not in this build: every step settles for its settle_s";
  }
  return MakeFixedSettleJudge();
}

}  // namespace samara::runtime
