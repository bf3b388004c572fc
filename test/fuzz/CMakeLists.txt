# libFuzzer harnesses, built only with -DSAMARA_FUZZ=ON (clang).
# samara_add_fuzzer(NAME SOURCES ... LIBS ...): the binary is fuzz_NAME and
# its seed corpus is test/fuzz/corpus/NAME/, an optional libFuzzer dictionary
# test/fuzz/dict/NAME.dict (scripts/fuzz.sh and scripts/fuzz-smoke.sh run each).
function(samara_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(fuzz_${name} ${ARG_SOURCES})
  target_link_libraries(fuzz_${name} PRIVATE ${ARG_LIBS})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(samara_fuzzers fuzz_${name})
endfunction()
add_subdirectory(csv)
add_subdirectory(dashboard)
add_subdirectory(logio)
add_subdirectory(ati)
add_subdirectory(odrive)
add_subdirectory(gpd3303)
add_subdirectory(tachometer)
add_subdirectory(power_module)
add_subdirectory(runtime)
add_subdirectory(campaign)
add_subdirectory(replay)
