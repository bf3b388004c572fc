# samara::driver_common — what every backend shares, below the instrument
# folders: device URIs, typed and typo-checked settings (the rig-file key
# check), a backend's URI-plus-table settings.
add_library(samara_driver_common
  backend_settings.cc
  device_uri.cc
  toml_settings.cc
)
add_library(samara::driver_common ALIAS samara_driver_common)
target_link_libraries(samara_driver_common
  PUBLIC samara::common tomlplusplus::tomlplusplus
  PRIVATE fmt::fmt)
