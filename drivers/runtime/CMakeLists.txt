# samara::driver_runtime — rig files, backend registry by URI scheme, safety
# guards and watchdog, and the runtime loop publishing on LCM (`samara drive`).
add_library(samara_driver_runtime
  backend_registry.cc
  campaign_console.cc
  campaign_runner.cc
  experiment.cc
  guards.cc
  lcm_convert.cc
  log_recorder.cc
  real_backends.cc
  rig_file.cc
  runtime.cc
  session.cc
  settle_judge.cc
  threaded_supply.cc
)
add_library(samara::driver_runtime ALIAS samara_driver_runtime)
target_link_libraries(samara_driver_runtime
  PUBLIC samara::common samara::driver_interfaces Threads::Threads samara::sim_bench samara::bus samara::lcmtypes tomlplusplus::tomlplusplus
         samara::logio samara::campaign samara::reduction samara::command_auth
  PRIVATE nlohmann_json::nlohmann_json
  PRIVATE fmt::fmt samara::lcm_schema)
# The real backends (real_backends.cc); each factory's header and library.
target_link_libraries(samara_driver_runtime PRIVATE
  samara::ati_netft samara::ati_daq samara::odrive samara::gpd3303 samara::power_module samara::tachometer)
# session_info_t carries the same version string `samara log` records
# (lib/logio): the project version and the build's git revision.
execute_process(COMMAND git -C ${SAMARA_SOURCE_ROOT} rev-parse --short=12 HEAD
                OUTPUT_VARIABLE SAMARA_RUNTIME_GIT_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE
                ERROR_QUIET)
if(NOT SAMARA_RUNTIME_GIT_REVISION)
  set(SAMARA_RUNTIME_GIT_REVISION unknown)
endif()
set_source_files_properties(session.cc PROPERTIES COMPILE_DEFINITIONS
  "SAMARA_RUNTIME_VERSION=\"${PROJECT_VERSION}\";SAMARA_RUNTIME_GIT_REVISION=\"${SAMARA_RUNTIME_GIT_REVISION}\"")
