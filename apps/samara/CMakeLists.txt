# The `samara` CLI: one executable, one source file per command group.
# Each group appends its own sources and libraries on its own lines below.
add_executable(samara main.cc command_io.cc)
target_link_libraries(samara PRIVATE CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json samara::common)
target_include_directories(samara PRIVATE ${SAMARA_SOURCE_ROOT})
target_compile_definitions(samara PRIVATE SAMARA_VERSION_STRING="${PROJECT_VERSION}")
# CLI11, nlohmann-json and toml++ are header-only and cost ~8 s per file
# that includes them: precompile them once for the whole CLI.
target_precompile_headers(samara PRIVATE <CLI/CLI.hpp> <nlohmann/json.hpp> <toml++/toml.h> <fmt/format.h>)

# Identification and forward models.
target_sources(samara PRIVATE sysid_commands.cc fit_json.cc model_commands.cc sysid_cli_support.cc command_spec.cc json_output.cc)
target_link_libraries(samara PRIVATE samara::inputs samara::sysid samara::models)
# Instruments.
target_sources(samara PRIVATE cal_command.cc)
target_link_libraries(samara PRIVATE samara::ati_calibration)
# Rig bring-up.
target_sources(samara PRIVATE doctor_command.cc)
target_link_libraries(samara PRIVATE samara::doctor)
# Recording.
target_sources(samara PRIVATE drive_command.cc stop_signals.cc)
target_link_libraries(samara PRIVATE samara::driver_runtime)
# Campaigns.
target_sources(samara PRIVATE run_command.cc campaign_console.cc run_dashboard.cc run_until_se.cc)
target_link_libraries(samara PRIVATE samara::campaign)
# HIL power sessions.
target_sources(samara PRIVATE hil_command.cc)
target_link_libraries(samara PRIVATE samara::hil samara::replay samara::report)
# Command keys for external control.
target_sources(samara PRIVATE key_command.cc)
target_link_libraries(samara PRIVATE samara::command_auth)
# Logs.
target_sources(samara PRIVATE log_commands.cc)
target_link_libraries(samara PRIVATE samara::logger samara::log_export)
# Reduction of recorded runs.
target_sources(samara PRIVATE reduce_command.cc replay_command.cc replay_json.cc)
target_link_libraries(samara PRIVATE samara::replay)
# Live dashboard.
target_sources(samara PRIVATE dashboard_command.cc)
target_link_libraries(samara PRIVATE samara::dashboard)
# Design optimization and stability.
target_sources(samara PRIVATE design_command.cc experiment_command.cc)
target_link_libraries(samara PRIVATE samara::design samara::report)
