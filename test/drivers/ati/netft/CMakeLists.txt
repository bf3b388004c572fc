samara_add_test(ati_netft_protocol_test SOURCES protocol_test.cc
  LIBS samara::ati_netft_protocol)
samara_add_test(ati_netft_sensor_test SOURCES netft_sensor_test.cc
  LIBS samara::ati_netft samara::netft_emulator)
