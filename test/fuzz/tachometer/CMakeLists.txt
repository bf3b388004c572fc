samara_add_fuzzer(ut372
  SOURCES fuzz_ut372.cc
  LIBS samara::tachometer_protocol)
samara_add_fuzzer(tach_line
  SOURCES fuzz_tach_line.cc
  LIBS samara::tachometer_protocol)
