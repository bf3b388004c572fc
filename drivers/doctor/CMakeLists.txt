# samara::doctor — `samara doctor RIG.toml`: checks every device of a rig
# file, the LCM URL and the clock, without moving anything. Above the
# instrument families (it asks each to identify itself), beside the runtime.
add_library(samara_doctor doctor.cc)
add_library(samara::doctor ALIAS samara_doctor)
target_link_libraries(samara_doctor
  PUBLIC samara::driver_runtime samara::device_node
  PRIVATE samara::ati_calibration samara::ati_netft samara::odrive samara::gpd3303
          samara::driver_common samara::net_io samara::bus fmt::fmt)
