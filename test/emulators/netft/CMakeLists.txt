# samara::netft_emulator — an ATI Net F/T on loopback with fault injection;
# netft_emulator — the same as a standalone program.
add_library(samara_netft_emulator netft_emulator.cc)
add_library(samara::netft_emulator ALIAS samara_netft_emulator)
target_link_libraries(samara_netft_emulator
  PUBLIC samara::ati_netft_protocol samara::net_io Threads::Threads
  PRIVATE samara::ati_common fmt::fmt)

if(SAMARA_EMULATOR_TOOLS)
  add_executable(netft_emulator netft_emulator_main.cc)
  target_link_libraries(netft_emulator PRIVATE samara::netft_emulator CLI11::CLI11)
endif()
