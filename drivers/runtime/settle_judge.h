// The settle judge a schedule asks for (experiment.h): a fixed settle time,
// or settling from the data (Experiment::settle.detect).
#pragma once

#include <memory>
#include <string>

#include "drivers/runtime/experiment.h"
#include "drivers/runtime/rig_file.h"

namespace samara::runtime {

// True when this build can settle from the data.
bool SettleDetectionAvailable();

// The judge for `experiment` on `rig`. When detection is asked for but
// cannot be had, the fixed settle time is used and *note says why.
std::unique_ptr<SettleJudge> MakeSettleJudge(const Experiment& experiment, const RigFile& rig,
                                             std::string* note);

}  // namespace samara::runtime
