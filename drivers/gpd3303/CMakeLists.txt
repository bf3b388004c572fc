# samara::gpd3303_protocol — pure GPD-3303S command/reply framing (no I/O).
add_library(samara_gpd3303_protocol
  protocol.cc
)
add_library(samara::gpd3303_protocol ALIAS samara_gpd3303_protocol)
target_link_libraries(samara_gpd3303_protocol PUBLIC samara::common PRIVATE fmt::fmt)

# samara::gpd3303 — the Gpd3303Supply backend (gpd3303:// URIs).
add_library(samara_gpd3303
  gpd3303_supply.cc
)
add_library(samara::gpd3303 ALIAS samara_gpd3303)
target_link_libraries(samara_gpd3303
  PUBLIC samara::gpd3303_protocol samara::driver_interfaces samara::serial_io
         tomlplusplus::tomlplusplus
  PRIVATE samara::driver_common fmt::fmt)
