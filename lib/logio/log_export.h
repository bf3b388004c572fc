// `samara export`: one CSV per channel of an LCM event log, decoded with the
// embedded lcmtypes/ schemas (see lcm_schema.h). Column rules are docs/cli.md's
// "Export details".
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "lib/common/file_io.h"
#include "lib/common/status.h"
#include "lib/logio/event_log.h"
#include "lib/logio/lcm_schema.h"

namespace samara::logio {

struct ExportOptions {
  std::string log_path;
  std::string out_dir;            // created if missing
  // Replace CSV files already in out_dir, each by an atomic rename. Without
  // it an existing CSV is refused before anything is written, and one that
  // appears while the export runs is never replaced.
  bool overwrite = false;
  // Files no CSV may be written over, even with overwrite (the log itself
  // always is one).
  std::vector<FileIdentity> inputs;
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

// Exports every channel but LCM_SELF_TEST (LCM's own traffic, neither
// exported nor reported). NotFound/InvalidArgument for an unreadable log or
// one that is not an LCM event log ("LOG: not an LCM event log"),
// FailedPrecondition if a CSV exists and !overwrite or is an input,
// DataLoss on a failed write. Each CSV is written under a temporary name
// and renamed into place when complete.
//
// An integer field with constants named after it in its type (run_marker_t
// `phase` and PHASE_REST = 0, ...; device_status_t `lifecycle_state` and
// LIFECYCLE_STATE_*) gets a column `FIELD_name` right after it: the
// constant's name without the prefix, lower case ("measure"), or
// "unknown" for a value no constant has.
Result<ExportReport> ExportLog(const ExportOptions& options);

// The file name (without ".csv") a channel gets before disambiguation: only
// [A-Za-z0-9_.-], no leading '.', at most 100 bytes, never empty.
std::string ChannelFileStem(const std::string& channel);

// A channel name safe to print on one terminal line (escapes control bytes).
std::string PrintableChannel(const std::string& channel);

}  // namespace samara::logio
