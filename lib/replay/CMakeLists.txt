# samara::replay — recorded logs to reductions, the same code for
# `samara reduce`, `samara replay` and the live campaign runner:
#   recorded_run      an event log → the plain series of each run (fast
#                     in-place decoding, sessions, two-source refusal)
#   rig_settings      what a reduction needs from the rig file in the log
#   log_reduction     every run through lib/reduction's windows and kinds
#   reduction_report  points CSV per kind, JSON, summary and warnings
add_library(samara_replay recorded_run.cc rig_settings.cc log_reduction.cc reduction_report.cc)
add_library(samara::replay ALIAS samara_replay)
target_link_libraries(samara_replay
  PUBLIC samara::common samara::logio samara::reduction nlohmann_json::nlohmann_json
  PRIVATE samara::lcmtypes samara::lcm_schema samara::sysid fmt::fmt tomlplusplus::tomlplusplus)
