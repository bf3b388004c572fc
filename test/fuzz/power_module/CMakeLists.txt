samara_add_fuzzer(power_line
  SOURCES fuzz_power_line.cc
  LIBS samara::power_module_protocol)
