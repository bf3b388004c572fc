# samara::replay — recorded logs to reductions, the same code for
# `samara reduce`, `samara replay` and the live campaign runner:
#   recorded_run      an event log → the plain series of each run (fast
#                     in-place decoding, sessions, two-source refusal)
#   rig_settings      what a reduction needs from the rig file in the log
#   log_reduction     every run through lib/reduction's windows and kinds
#   reduction_report  points CSV per kind, JSON, summary and warnings
#   sim_truth         a simulated rig's truth keys (docs/cli.md)
#   pipeline          logs or campaign folders → points → every identification
#   replay_files      the points and coefficient CSVs and report.html of a replay
#   hil_replay        the logs' hil runs → lib/hil's session (samara hil, samara replay)
#   se_targets        `samara run --until-se`: target SEs, checked after every run
find_package(LibLZMA REQUIRED)  # Debian liblzma-dev: the shipped campaigns are NAME.lcm.xz
add_library(samara_replay recorded_run.cc rig_settings.cc log_reduction.cc reduction_report.cc
  sim_truth.cc pipeline.cc replay_files.cc hil_replay.cc se_targets.cc)
add_library(samara::replay ALIAS samara_replay)
target_link_libraries(samara_replay
  PUBLIC samara::common samara::logio samara::reduction samara::sysid samara::models samara::report
         samara::campaign samara::hil nlohmann_json::nlohmann_json
  PRIVATE LibLZMA::LibLZMA samara::lcmtypes samara::lcm_schema fmt::fmt tomlplusplus::tomlplusplus)
