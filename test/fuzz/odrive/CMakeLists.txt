samara_add_fuzzer(odrive_reply
  SOURCES fuzz_odrive_reply.cc
  LIBS samara::odrive_protocol)
