// `samara export`: one CSV per channel of an LCM event log, decoded with the
// embedded lcmtypes/ schemas (see lcm_schema.h). Column rules are CLI.md's
// "Export details".
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "lib/common/status.h"
#include "lib/logio/event_log.h"
#include "lib/logio/lcm_schema.h"

namespace samara::logio {

struct ExportOptions {
  std::string log_path;
  std::string out_dir;            // created if missing
  bool overwrite = false;         // replace CSV files already in out_dir
  const LcmTypeRegistry* types = nullptr;  // nullptr: SamaraTypes()
};

struct ChannelExport {
  std::string channel;
  std::string type_name;        // "samara.force_torque_t"
  std::string file;             // path of the CSV written
  uint64_t rows = 0;
  uint64_t undecodable = 0;     // messages cut short or of another type, skipped
  size_t columns = 0;
};

struct SkippedChannel {
  std::string channel;
  uint64_t fingerprint = 0;     // of its first message (0 if shorter than 8 bytes)
  uint64_t messages = 0;
};

struct ExportReport {
  std::vector<ChannelExport> exported;
  std::vector<SkippedChannel> skipped;  // types samara does not know
  ReadStats read_stats;
};

// Exports every channel. NotFound/InvalidArgument for an unreadable log or
// one that is not an LCM event log ("LOG: not an LCM event log"),
// FailedPrecondition if a CSV exists and !overwrite, DataLoss on a failed write.
Result<ExportReport> ExportLog(const ExportOptions& options);

// The file name (without ".csv") a channel gets before disambiguation: only
// [A-Za-z0-9_.-], no leading '.', at most 100 bytes, never empty.
std::string ChannelFileStem(const std::string& channel);

// A channel name safe to print on one terminal line (escapes control bytes).
std::string PrintableChannel(const std::string& channel);

}  // namespace samara::logio
