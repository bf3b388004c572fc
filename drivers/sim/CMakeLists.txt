# samara::sim_bench — the simulated bench (sim://): one virtual rig with a
# simulated clock, driven by lib/models, behind the five device interfaces.
# Never depends on lib/sysid or LCM.
add_library(samara_sim_bench
  sim_params.cc
  sim_rig.cc
  sim_devices.cc
)
add_library(samara::sim_bench ALIAS samara_sim_bench)
target_link_libraries(samara_sim_bench
  PUBLIC samara::driver_interfaces samara::driver_common samara::models tomlplusplus::tomlplusplus
  PRIVATE fmt::fmt)
