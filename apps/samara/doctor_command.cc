// samara doctor RIG.toml [--json F] [--url URL] [--as-user NAME] — checks a
// rig without moving anything and prints one PASS/WARN/FAIL line per item
// (docs/cli.md, "Rig bring-up"); exit 0 when nothing FAILs, 4 (device fault)
// when something does.
#include <fmt/format.h>

#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "apps/samara/command_io.h"
#include "apps/samara/commands.h"
#include "apps/samara/exit_codes.h"
#include "apps/samara/sysid_cli_support.h"
#include "drivers/doctor/doctor.h"
#include "lib/bus/lcm_bus.h"

namespace samara::cli {
namespace {

struct DoctorCommandOptions {
  std::string rig_path;
  std::string json;
  std::string url;
  std::string as_user;
  int timeout_ms = 1000;
};

void RunDoctorCommand(const DoctorCommandOptions& o) {
  Result<runtime::RigFile> rig = runtime::LoadRigFile(o.rig_path);
  if (!rig.ok()) throw CommandError{rig.status().message(), kExitBadInput};
  doctor::DoctorOptions options;
  options.lcm_url = o.url.empty() ? bus::DefaultLcmUrl() : o.url;
  options.timeout = std::chrono::milliseconds(o.timeout_ms);
  if (!o.as_user.empty()) {
    Result<io::Credentials> who = io::Credentials::ForUser(o.as_user);
    if (!who.ok()) throw CommandError{"--as-user: " + who.status().message(), kExitBadInput};
    options.as_user = *who;
  }
  const std::vector<doctor::Check> checks = doctor::RunDoctor(*rig, options);

  int counts[3] = {0, 0, 0};
  int bad_input = 0;
  nlohmann::json list = nlohmann::json::array();
  for (const doctor::Check& c : checks) {
    ++counts[static_cast<int>(c.status)];
    if (c.status == doctor::Verdict::kFail && c.bad_input) ++bad_input;
    fmt::print("{}  {}: {}: {}\n", doctor::VerdictName(c.status), c.device, c.check, c.message);
    list.push_back({{"device", c.device},
                    {"check", c.check},
                    {"status", doctor::VerdictName(c.status)},
                    {"message", c.message}});
  }
  fmt::print("{}: {} passed, {} warnings, {} failed\n", o.rig_path, counts[0], counts[1],
             counts[2]);
  std::fflush(stdout);
  if (!o.json.empty()) {
    nlohmann::json out = {
        {"command", "doctor"},
        {"rig", o.rig_path},
        {"lcm_url", options.lcm_url},
        {"checks", std::move(list)},
        {"summary", {{"pass", counts[0]}, {"warn", counts[1]}, {"fail", counts[2]}}}};
    WriteJsonOrThrow(o.json, out);
  }
  if (counts[2] > 0) {
    throw CommandError{fmt::format("{} check{} failed: the fix is on each FAIL line", counts[2],
                                   counts[2] == 1 ? "" : "s"),
                       bad_input == counts[2] ? kExitBadInput : kExitDeviceFault};
  }
}

}  // namespace

void AddDoctorCommand(CLI::App& app) {
  auto o = std::make_shared<DoctorCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "doctor",
      "Check a rig without moving anything: device nodes, Net F/T, supply, ODrive, LCM, clock");
  cmd->add_option("rig", o->rig_path, "the rig file")->required();
  cmd->add_option("--json", o->json, "write the checks as JSON (key checks)");
  cmd->add_option(
      "--url", o->url,
      "the LCM URL to check (default: LCM_DEFAULT_URL, else udpm://239.255.76.67:7667?ttl=0)");
  cmd->add_option("--as-user", o->as_user,
                  "check the device nodes for this account (a login name or uid), e.g. the "
                  "operator's when run by root");
  cmd->add_option("--timeout-ms", o->timeout_ms, "per network request (default 1000)")
      ->check(CLI::Range(1, 60000));
  DeclareFiles(cmd, {"rig"}, {"--json"}).Run([o] { RunDoctorCommand(*o); });
}

}  // namespace samara::cli
