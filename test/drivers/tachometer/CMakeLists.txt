samara_add_test(ut372_protocol_test
  SOURCES ut372_protocol_test.cc
  LIBS samara::tachometer_protocol)
samara_add_test(tach_line_protocol_test
  SOURCES line_protocol_test.cc
  LIBS samara::tachometer_protocol)
samara_add_test(tachometer_test
  SOURCES tachometer_test.cc
  LIBS samara::tachometer samara::tachometer_emulator)
