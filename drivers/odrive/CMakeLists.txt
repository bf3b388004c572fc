# samara::odrive_protocol — pure ODrive ASCII framing and parsing (no I/O).
add_library(samara_odrive_protocol
  protocol.cc
)
add_library(samara::odrive_protocol ALIAS samara_odrive_protocol)
target_link_libraries(samara_odrive_protocol PUBLIC samara::common PRIVATE fmt::fmt)

# samara::serial_backend_settings — scheme:///dev/tty…?k=v URIs and settings
# tables of the serial backends (used by drivers/gpd3303 too).
add_library(samara_serial_backend_settings serial_backend_settings.cc)
add_library(samara::serial_backend_settings ALIAS samara_serial_backend_settings)
target_link_libraries(samara_serial_backend_settings
  PUBLIC samara::common samara::sim_bench tomlplusplus::tomlplusplus
  PRIVATE fmt::fmt)

# samara::odrive — the OdriveTurntable backend (odrive:// URIs).
find_package(spdlog REQUIRED)
add_library(samara_odrive
  odrive_turntable.cc
)
add_library(samara::odrive ALIAS samara_odrive)
target_link_libraries(samara_odrive
  PUBLIC samara::odrive_protocol samara::driver_interfaces samara::serial_io
         tomlplusplus::tomlplusplus
  PRIVATE samara::serial_backend_settings spdlog::spdlog fmt::fmt)
