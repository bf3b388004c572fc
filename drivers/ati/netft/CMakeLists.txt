# samara::ati_netft_protocol — pure RDT / READCALINFO / netftapi2.xml codec.
# samara::ati_netft — the Net F/T ForceTorqueSensor (netft://HOST[:PORT]).
find_package(spdlog REQUIRED)
add_library(samara_ati_netft_protocol protocol.cc)
add_library(samara::ati_netft_protocol ALIAS samara_ati_netft_protocol)
target_link_libraries(samara_ati_netft_protocol PUBLIC samara::common PRIVATE samara::ati_common fmt::fmt)

add_library(samara_ati_netft netft_sensor.cc)
add_library(samara::ati_netft ALIAS samara_ati_netft)
target_link_libraries(samara_ati_netft
  PUBLIC samara::ati_netft_protocol samara::ati_common samara::driver_interfaces samara::net_io
         tomlplusplus::tomlplusplus
  PRIVATE samara::driver_common spdlog::spdlog fmt::fmt)
