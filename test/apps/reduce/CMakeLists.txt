# End-to-end tests of `samara reduce` on logs the test writes, and one that
# lcm-logger records (the tool found at configure time, never on PATH).
samara_add_test(reduce_cli_test SOURCES reduce_cli_test.cc
  LIBS samara::logio samara::lcmtypes samara::common samara::bus samara::models samara::sysid
       nlohmann_json::nlohmann_json fmt::fmt)
add_dependencies(reduce_cli_test samara)
if(NOT LCM_LOGGER_EXECUTABLE)
  message(FATAL_ERROR "lcm-logger is needed by the tests (Debian: liblcm-bin)")
endif()
target_compile_definitions(reduce_cli_test PRIVATE LCM_LOGGER_PATH="${LCM_LOGGER_EXECUTABLE}")
