// libFuzzer harness for the rig-file parser: any bytes give a RigFile or a
// Status, never a crash; a parsed schedule's phases build.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "drivers/runtime/experiment.h"
#include "drivers/runtime/rig_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  samara::Result<samara::runtime::RigFile> rig = samara::runtime::ParseRigFile(text, "fuzz.toml");
  if (rig.ok() && rig->experiment) {
    (void)samara::runtime::CheckRampTimes(*rig->experiment, rig->limits);
    if (rig->experiment->steps.size() * static_cast<size_t>(rig->experiment->repeats) < 100000) {
      (void)samara::runtime::BuildPhases(*rig->experiment);
    }
  }
  return 0;
}
