# samara::tachometer_emulator — UT372 (pty byte stream or HID reports on a
# socket pair) and generic line tachometer on a pty, with fault injection.
add_library(samara_tachometer_emulator tachometer_emulator.cc)
add_library(samara::tachometer_emulator ALIAS samara_tachometer_emulator)
target_link_libraries(samara_tachometer_emulator
  PUBLIC samara::tachometer_protocol samara::serial_io samara::io_fd)

if(SAMARA_EMULATOR_TOOLS)
  add_executable(samara_tach_emulator tachometer_emulator_main.cc)
  target_link_libraries(samara_tach_emulator PRIVATE samara::tachometer_emulator CLI11::CLI11 fmt::fmt)
endif()
