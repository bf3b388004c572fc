samara_add_fuzzer(gpd3303_reply
  SOURCES fuzz_gpd3303_reply.cc
  LIBS samara::gpd3303_protocol)
