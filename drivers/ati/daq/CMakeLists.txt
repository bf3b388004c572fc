# samara::ati_calibration — .cal calibration files (ATIDAQ's construction).
# samara::ati_daq — the DAQ-path ForceTorqueSensor (atidaq+file://, atidaq+sim://).
add_library(samara_ati_calibration calibration.cc)
add_library(samara::ati_calibration ALIAS samara_ati_calibration)
target_link_libraries(samara_ati_calibration PUBLIC samara::ati_common PRIVATE fmt::fmt)

add_library(samara_ati_daq daq_sensor.cc daq_source.cc)
add_library(samara::ati_daq ALIAS samara_ati_daq)
target_link_libraries(samara_ati_daq
  PUBLIC samara::ati_calibration samara::driver_interfaces tomlplusplus::tomlplusplus
  PRIVATE samara::driver_common samara::common fmt::fmt)
