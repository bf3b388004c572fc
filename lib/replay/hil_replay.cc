#include "lib/replay/hil_replay.h"

#include <fmt/format.h>

#include <filesystem>

namespace samara::replay {

Result<HilLogs> ReduceHilLogs(const std::vector<const RecordedLog*>& logs,
                              const std::vector<const LogReduction*>& reductions) {
  if (logs.size() != reductions.size())
    return InvalidArgumentError("ReduceHilLogs: one reduction per log");
  HilLogs out;
  std::vector<hil::HilRunInput> inputs;
  bool have_plan = false;
  for (size_t l = 0; l < logs.size(); ++l) {
    const RecordedLog& log = *logs[l];
    const std::string name = std::filesystem::path(log.path).filename().string();
    for (const RunReduction& rr : reductions[l]->runs) {
      if (rr.kind != "hil") continue;
      const RecordedRun& run = log.runs[rr.run];
      if (!have_plan) {
        if (run.plan_toml.empty()) {
          return FailedPreconditionError(
              fmt::format("{}: the HIL run {} carries no plan: the robot's mass ([hil] mass_kg) "
                          "is unknown",
                          log.path, run.config));
        }
        const std::string plan_name =
            run.session >= 0 ? log.sessions[run.session].plan_file_name : "plan";
        Result<campaign::Plan> plan =
            campaign::ParsePlan(run.plan_toml, plan_name.empty() ? "plan" : plan_name, "");
        if (!plan.ok())
          return InvalidArgumentError(log.path + ": its plan: " + plan.status().message());
        if (!plan->hil) {
          return FailedPreconditionError(fmt::format(
              "{}: the plan it carries ({}) has no [hil] table: the robot's mass is unknown",
              log.path, plan_name));
        }
        out.plan = std::move(*plan);
        have_plan = true;
        if (!run.rig_toml.empty()) {
          Result<std::optional<hil::HilTruth>> truth =
              hil::ParseHilTruth(run.rig_toml, run.rig_source);
          if (!truth.ok()) return truth.status();
          out.truth = *truth;
        }
        if (run.session >= 0) {
          const SessionInfo& si = log.sessions[run.session];
          out.sources.push_back(fmt::format("plan: {} (carried by the log)", si.plan_file_name));
          out.sources.push_back(fmt::format("rig: {} ({}){}", si.rig_name, si.rig_file_name,
                                            out.truth ? ", simulated" : ""));
          out.sources.push_back(fmt::format("recorded by samara {} ({}) on {}", si.software_version,
                                            si.command, si.hostname));
        }
      }
      hil::HilRunInput in;
      in.config = run.config;
      in.log = name;
      in.windows = &rr.windows;
      in.geometry = rr.geometry;
      for (const campaign::PlannedRun& p : out.plan.runs)
        if (p.config == run.config) in.planned = &p;
      inputs.push_back(in);
      out.runs.push_back({fmt::format("run {} {} ({})", out.runs.size() + 1, run.config, name),
                          &run.series, &rr.windows});
    }
    out.sources.insert(out.sources.begin(), fmt::format("log: {} ({} bytes, {} events)", log.path,
                                                        log.bytes, log.read.events));
  }
  if (inputs.empty()) return NotFoundError("the logs hold no hil run");
  Result<hil::HilSession> s = hil::ReduceHilSession(inputs, *out.plan.hil);
  if (!s.ok()) return s.status();
  out.session = std::move(*s);
  return out;
}

Result<std::unique_ptr<HilRecording>> ReadHilLogs(const std::vector<std::string>& paths) {
  auto rec = std::make_unique<HilRecording>();
  rec->logs.reserve(paths.size());
  rec->reductions.reserve(paths.size());
  for (const std::string& path : paths) {
    Result<RecordedLog> log = ReadRecordedLog(path);
    if (!log.ok()) return log.status();
    Result<LogReduction> red = ReduceRecordedLog(*log);
    if (!red.ok()) return Status(red.status().code(), path + ": " + red.status().message());
    rec->logs.push_back(std::move(*log));
    rec->reductions.push_back(std::move(*red));
  }
  std::vector<const RecordedLog*> lp;
  std::vector<const LogReduction*> rp;
  for (size_t i = 0; i < rec->logs.size(); ++i) {
    lp.push_back(&rec->logs[i]);
    rp.push_back(&rec->reductions[i]);
  }
  Result<HilLogs> h = ReduceHilLogs(lp, rp);
  if (!h.ok()) return h.status();
  rec->hil = std::move(*h);
  return rec;
}

}  // namespace samara::replay
