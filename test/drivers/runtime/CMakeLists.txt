samara_add_test(driver_guards_test SOURCES guards_test.cc LIBS samara::driver_runtime)
samara_add_test(rig_file_test SOURCES rig_file_test.cc LIBS samara::driver_runtime)
samara_add_test(driver_runtime_test SOURCES runtime_test.cc LIBS samara::driver_runtime)
samara_add_test(driver_session_test SOURCES session_test.cc LIBS samara::driver_runtime)
samara_add_test(publish_alloc_test SOURCES publish_alloc_test.cc LIBS samara::driver_runtime)
samara_add_test(threaded_supply_test SOURCES threaded_supply_test.cc LIBS samara::driver_runtime)

# libFuzzer harness for the rig-file parser (-DSAMARA_FUZZ=ON, clang). Its
# binary goes next to the others in test/fuzz/ so scripts/fuzz-smoke.sh runs
# it; the seed corpus is test/fuzz/corpus/rig_file/.
if(SAMARA_FUZZ)
  add_executable(fuzz_rig_file rig_file_fuzzer.cc)
  target_link_libraries(fuzz_rig_file PRIVATE samara::driver_runtime)
  target_link_options(fuzz_rig_file PRIVATE -fsanitize=fuzzer)
  set_target_properties(fuzz_rig_file PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/test/fuzz/rig_file)
  add_dependencies(samara_fuzzers fuzz_rig_file)
endif()
samara_add_test(campaign_runner_test SOURCES campaign_runner_test.cc
  LIBS samara::driver_runtime samara::campaign samara::logio samara::models nlohmann_json::nlohmann_json fmt::fmt)
