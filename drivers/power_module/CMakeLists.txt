# samara::power_module_protocol — pure line protocol (PROTOCOL.md), scaling,
# sequence and clock bookkeeping; fuzzed by test/fuzz/power_module.
add_library(samara_power_module_protocol protocol.cc)
add_library(samara::power_module_protocol ALIAS samara_power_module_protocol)
target_link_libraries(samara_power_module_protocol PUBLIC samara::common PRIVATE fmt::fmt)

# samara::current_transducer — a CurrentTransducer (LEM GHS 10-SME, ACS712)
# from TOML settings, for analog current channels on a DAQ.
add_library(samara_current_transducer transducer_settings.cc)
add_library(samara::current_transducer ALIAS samara_current_transducer)
target_link_libraries(samara_current_transducer
  PUBLIC samara::power_module_protocol tomlplusplus::tomlplusplus
  PRIVATE samara::driver_common fmt::fmt)

# samara::power_module — the PowerSensor backend (powermod://, powermod+udp://).
add_library(samara_power_module power_module_sensor.cc)
add_library(samara::power_module ALIAS samara_power_module)
target_link_libraries(samara_power_module
  PUBLIC samara::power_module_protocol samara::driver_interfaces samara::driver_common tomlplusplus::tomlplusplus
  PRIVATE samara::serial_io samara::net_io fmt::fmt)
