# samara::tachometer_protocol — pure UT372/CH9325 de-framing and packet
# parsing, and the generic speed-line parser; fuzzed by test/fuzz/tachometer.
add_library(samara_tachometer_protocol ut372_protocol.cc line_protocol.cc)
add_library(samara::tachometer_protocol ALIAS samara_tachometer_protocol)
target_link_libraries(samara_tachometer_protocol PUBLIC samara::common PRIVATE fmt::fmt)

# samara::tachometer — the Tachometer backends (ut372://, ut372+serial://,
# tachline://) over hidraw and serial transports.
add_library(samara_tachometer tachometer.cc)
add_library(samara::tachometer ALIAS samara_tachometer)
target_link_libraries(samara_tachometer
  PUBLIC samara::tachometer_protocol samara::driver_interfaces tomlplusplus::tomlplusplus
  PRIVATE samara::driver_common samara::serial_io samara::io_fd fmt::fmt)
