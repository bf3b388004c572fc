# samara::driver_runtime — rig files, backend registry by URI scheme, safety
# guards and watchdog, and the runtime loop publishing on LCM (`samara drive`).
add_library(samara_driver_runtime
  backend_registry.cc
  experiment.cc
  guards.cc
  lcm_convert.cc
  real_backends.cc
  rig_file.cc
  runtime.cc
  threaded_supply.cc
)
add_library(samara::driver_runtime ALIAS samara_driver_runtime)
target_link_libraries(samara_driver_runtime
  PUBLIC samara::driver_interfaces Threads::Threads samara::sim_bench samara::bus samara::lcmtypes tomlplusplus::tomlplusplus
  PRIVATE fmt::fmt)
# The real backends (real_backends.cc); each factory's header and library.
target_link_libraries(samara_driver_runtime PRIVATE
  samara::ati_netft samara::ati_daq samara::odrive samara::gpd3303 samara::power_module samara::tachometer)
