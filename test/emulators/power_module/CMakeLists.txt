# samara::power_module_emulator — the power module on a pty or over UDP to
# 127.0.0.1, with fault injection and a ledger of what a driver must count.
add_library(samara_power_module_emulator power_module_emulator.cc)
add_library(samara::power_module_emulator ALIAS samara_power_module_emulator)
target_link_libraries(samara_power_module_emulator
  PUBLIC samara::power_module_protocol samara::serial_io samara::net_io
  PRIVATE fmt::fmt)

if(SAMARA_EMULATOR_TOOLS)
  add_executable(samara_powermod_emulator power_module_emulator_main.cc)
  target_link_libraries(samara_powermod_emulator PRIVATE samara::power_module_emulator CLI11::CLI11)
endif()
