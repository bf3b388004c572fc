# fuzz_logio: the LCM event-log reader on arbitrary bytes.
# fuzz_logio_schema: the .lcm parser and the generic message decoder, checked
# against lcm-gen's decoders of the samara types.
samara_add_fuzzer(logio SOURCES fuzz_logio.cc LIBS samara::logio)
samara_add_fuzzer(logio_schema SOURCES fuzz_logio_schema.cc LIBS samara::lcm_schema samara::lcmtypes)
