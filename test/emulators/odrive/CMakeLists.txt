# samara::odrive_emulator — an ODrive on a pseudo-terminal, with fault
# injection, for the driver tests.
add_library(samara_odrive_emulator odrive_emulator.cc)
add_library(samara::odrive_emulator ALIAS samara_odrive_emulator)
target_link_libraries(samara_odrive_emulator
  PUBLIC samara::odrive_protocol samara::serial_io Threads::Threads
  PRIVATE fmt::fmt)

# odrive_emulator — the same as a standalone program.
if(SAMARA_EMULATOR_TOOLS)
  add_executable(odrive_emulator odrive_emulator_main.cc)
  target_link_libraries(odrive_emulator PRIVATE samara::odrive_emulator CLI11::CLI11)
endif()
