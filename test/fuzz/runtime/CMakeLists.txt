# The rig-file parser (drivers/runtime/rig_file.h). Seeds:
# test/fuzz/corpus/rig_file/.
samara_add_fuzzer(rig_file SOURCES fuzz_rig_file.cc LIBS samara::driver_runtime)
