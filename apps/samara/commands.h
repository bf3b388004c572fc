// Each command group of the `samara` CLI registers itself here: one
// subcommand per file, each with an options struct, a setup function and a
// run function (CLI11's subcom_in_files layout).
#pragma once

#include <string>

#include <CLI/CLI.hpp>

namespace samara::cli {

// Commands signal failure by throwing CommandError; main() prints its
// message on stderr as the one line the user sees and exits non-zero.
struct CommandError {
  std::string message;
  int exit_code = 1;
};

void AddSysidCommands(CLI::App& app);  // sysid_commands.cc: sysid ctcq|wing|motor|tare|prop
void AddModelCommands(CLI::App& app);  // model_commands.cc: model wing|prop
void AddCalCommand(CLI::App& app);     // cal_command.cc: cal
void AddDriveCommand(CLI::App& app);   // drive_command.cc: drive
void AddLogCommands(CLI::App& app);    // log_commands.cc: log, export
void AddReduceCommand(CLI::App& app);  // reduce_command.cc: reduce
void AddDoctorCommand(CLI::App& app);  // doctor_command.cc: doctor
void AddDashboardCommand(CLI::App& app);  // dashboard_command.cc: dashboard
void AddDesignCommand(CLI::App& app);  // design_command.cc: design
void AddExperimentCommand(CLI::App& app);  // experiment_command.cc: experiment
void AddRunCommand(CLI::App& app);     // run_command.cc: run
void AddReplayCommand(CLI::App& app);  // replay_command.cc: replay
void AddHilCommand(CLI::App& app);     // hil_command.cc: hil
void AddKeyCommand(CLI::App& app);     // key_command.cc: key new

}  // namespace samara::cli
