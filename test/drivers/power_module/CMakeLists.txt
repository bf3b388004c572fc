samara_add_test(power_module_protocol_test
  SOURCES protocol_test.cc
  LIBS samara::power_module_protocol)
samara_add_test(power_module_sensor_test
  SOURCES power_module_sensor_test.cc
  LIBS samara::power_module samara::power_module_emulator)
samara_add_test(current_transducer_test
  SOURCES transducer_settings_test.cc
  LIBS samara::current_transducer)
