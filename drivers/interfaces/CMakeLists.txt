# samara::driver_interfaces — sample structs, device interfaces and the
# shared lifecycle state machine.
add_library(samara_driver_interfaces
  lifecycle_device.cc
)
add_library(samara::driver_interfaces ALIAS samara_driver_interfaces)
target_link_libraries(samara_driver_interfaces PUBLIC samara::common)
