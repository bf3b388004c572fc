# Tests of lib/logio. The test-only LCM types in types/ are generated with
# lcm-gen, so the run-time schema parser and decoder are checked against
# lcm-gen's own fingerprints and encoders.
set(SAMARA_TEST_LCM ${CMAKE_CURRENT_SOURCE_DIR}/types/samara_test_types.lcm)
set(SAMARA_TEST_LCM_GEN ${CMAKE_CURRENT_BINARY_DIR}/gen)
set(SAMARA_TEST_LCM_HEADERS
  ${SAMARA_TEST_LCM_GEN}/samara_test/inner_t.hpp
  ${SAMARA_TEST_LCM_GEN}/samara_test/outer_t.hpp
  ${SAMARA_TEST_LCM_GEN}/samara_test/no_utime_t.hpp)
add_custom_command(
  OUTPUT ${SAMARA_TEST_LCM_HEADERS}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${SAMARA_TEST_LCM_GEN}
  COMMAND ${LCM_GEN_EXECUTABLE} --cpp --cpp-hpath ${SAMARA_TEST_LCM_GEN} ${SAMARA_TEST_LCM}
  DEPENDS ${SAMARA_TEST_LCM}
  VERBATIM)
add_custom_target(samara_logio_test_types DEPENDS ${SAMARA_TEST_LCM_HEADERS})

samara_add_test(event_log_test SOURCES event_log_test.cc
  LIBS samara::logio samara::lcmtypes samara::bus Threads::Threads)
samara_add_test(lcm_schema_test SOURCES lcm_schema_test.cc
  LIBS samara::lcm_schema samara::lcmtypes)
samara_add_test(log_export_test SOURCES log_export_test.cc
  LIBS samara::log_export samara::lcmtypes)
samara_add_test(logger_test SOURCES logger_test.cc
  LIBS samara::logger samara::lcmtypes samara::bus Threads::Threads)
foreach(t lcm_schema_test log_export_test)
  add_dependencies(${t} samara_logio_test_types)
  target_include_directories(${t} PRIVATE ${SAMARA_TEST_LCM_GEN})
  target_compile_definitions(${t} PRIVATE SAMARA_TEST_LCM_FILE="${SAMARA_TEST_LCM}"
                             SAMARA_LCMTYPES_DIR="${SAMARA_SOURCE_ROOT}/lcmtypes")
endforeach()
# The interop tests run the tools found at configure time (top-level
# CMakeLists.txt), never whatever is on PATH when they run.
if(NOT LCM_LOGGER_EXECUTABLE OR NOT LCM_LOGPLAYER_EXECUTABLE)
  message(FATAL_ERROR "lcm-logger and lcm-logplayer are needed by the tests (Debian: liblcm-bin)")
endif()
target_compile_definitions(event_log_test PRIVATE
  LCM_LOGGER_PATH="${LCM_LOGGER_EXECUTABLE}" LCM_LOGGER_VERSION="${LCM_LOGGER_VERSION}"
  LCM_LOGPLAYER_PATH="${LCM_LOGPLAYER_EXECUTABLE}" LCM_LOGPLAYER_VERSION="${LCM_LOGPLAYER_VERSION}")
