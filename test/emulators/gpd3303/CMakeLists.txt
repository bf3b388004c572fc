# samara::gpd3303_emulator — a GPD-3303S on a pseudo-terminal, with the
# instrument's timing (scaled) and fault injection, for the driver tests.
add_library(samara_gpd3303_emulator gpd3303_emulator.cc)
add_library(samara::gpd3303_emulator ALIAS samara_gpd3303_emulator)
target_link_libraries(samara_gpd3303_emulator
  PUBLIC samara::gpd3303_protocol samara::serial_io Threads::Threads
  PRIVATE fmt::fmt)

# gpd3303_emulator — the same as a standalone program.
if(SAMARA_EMULATOR_TOOLS)
  add_executable(gpd3303_emulator gpd3303_emulator_main.cc)
  target_link_libraries(gpd3303_emulator PRIVATE samara::gpd3303_emulator CLI11::CLI11)
endif()
