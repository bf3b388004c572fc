samara_add_test(ati_calibration_test SOURCES xml_test.cc calibration_test.cc tool_transform_test.cc
  LIBS samara::ati_calibration)
samara_add_test(ati_daq_sensor_test SOURCES daq_sensor_test.cc LIBS samara::ati_daq fmt::fmt)
