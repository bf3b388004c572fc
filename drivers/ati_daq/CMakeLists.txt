# samara::ati_common — what both ATI backends share: a strict small XML
# reader, unit factors, the tool transform and strict settings readers.
# samara::ati_calibration — .cal calibration files.
# samara::ati_daq — the DAQ-path ForceTorqueSensor (atidaq+file://).
add_library(samara_ati_common
  settings.cc
  tool_transform.cc
  units.cc
  xml.cc
)
add_library(samara::ati_common ALIAS samara_ati_common)
target_link_libraries(samara_ati_common
  PUBLIC samara::common Eigen3::Eigen tomlplusplus::tomlplusplus
  PRIVATE fmt::fmt)

add_library(samara_ati_calibration calibration.cc)
add_library(samara::ati_calibration ALIAS samara_ati_calibration)
target_link_libraries(samara_ati_calibration PUBLIC samara::ati_common PRIVATE fmt::fmt)

add_library(samara_ati_daq daq_sensor.cc daq_source.cc)
add_library(samara::ati_daq ALIAS samara_ati_daq)
target_link_libraries(samara_ati_daq
  PUBLIC samara::ati_calibration samara::driver_interfaces tomlplusplus::tomlplusplus
  PRIVATE samara::common fmt::fmt)
