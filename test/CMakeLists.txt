# test/ mirrors the source tree. samara_add_test(NAME SOURCES ... LIBS ...)
# is the one way a test is added; each test gets a 120 s timeout and the
# datasets path through samara::test_support.
include(GoogleTest)

function(samara_add_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} samara::test_support GTest::gtest GTest::gtest_main)
  # The CLI tests (test/apps/) start samara and read what it wrote; their
  # own code computes nothing, and at -O0 they compile in half the time
  # (measured: cli_commands_test.cc under ASan, 20.4 s at -O1, 9.7 s at -O0).
  if(CMAKE_CURRENT_SOURCE_DIR MATCHES "/test/apps(/|$)")
    target_compile_options(${name} PRIVATE -O0)
  endif()
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 120)
  endif()
  set(props TIMEOUT ${ARG_TIMEOUT})
  if(ARG_LABELS)
    list(APPEND props LABELS "${ARG_LABELS}")
  endif()
  if(SAMARA_SANITIZE)
    # The suppressions of leaks inside Debian's libraries, in every test and
    # in the samara processes the CLI tests start (they inherit it).
    list(APPEND props ENVIRONMENT
         "LSAN_OPTIONS=suppressions=${SAMARA_SOURCE_ROOT}/test/sanitizer/lsan.supp:print_suppressions=0")
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ${props})
endfunction()

if(SAMARA_FUZZ)
  # Every libFuzzer harness and nothing else (scripts/build.sh --fuzz); the
  # harnesses live in test/fuzz/, one folder per source folder.
  add_custom_target(samara_fuzzers)
endif()

add_subdirectory(support)
add_subdirectory(lib)
add_subdirectory(drivers)
add_subdirectory(apps)
add_subdirectory(emulators)
if(SAMARA_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(SAMARA_FUZZ)
  add_subdirectory(fuzz)
endif()
