samara_add_test(odrive_protocol_test
  SOURCES protocol_test.cc
  LIBS samara::odrive_protocol)

samara_add_test(odrive_turntable_test
  SOURCES odrive_turntable_test.cc
  LIBS samara::odrive samara::odrive_emulator)
