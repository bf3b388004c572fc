# samara::odrive_protocol — pure ODrive ASCII framing and parsing (no I/O).
add_library(samara_odrive_protocol
  protocol.cc
)
add_library(samara::odrive_protocol ALIAS samara_odrive_protocol)
target_link_libraries(samara_odrive_protocol PUBLIC samara::common PRIVATE fmt::fmt)

# samara::odrive — the OdriveTurntable backend (odrive:// URIs).
find_package(spdlog REQUIRED)
add_library(samara_odrive
  odrive_turntable.cc
)
add_library(samara::odrive ALIAS samara_odrive)
target_link_libraries(samara_odrive
  PUBLIC samara::odrive_protocol samara::driver_interfaces samara::serial_io
         tomlplusplus::tomlplusplus
  PRIVATE samara::driver_common spdlog::spdlog fmt::fmt)
