# End-to-end tests of `samara reduce` on logs the test writes (and one that
# lcm-logger records, found here at configure time, never on PATH).
samara_add_test(reduce_cli_test SOURCES reduce_cli_test.cc
  LIBS samara::logio samara::lcmtypes samara::common samara::bus samara::models samara::sysid
       nlohmann_json::nlohmann_json fmt::fmt)
add_dependencies(reduce_cli_test samara)
find_program(SAMARA_LCM_LOGGER_EXECUTABLE lcm-logger)
if(SAMARA_LCM_LOGGER_EXECUTABLE)
  target_compile_definitions(reduce_cli_test PRIVATE SAMARA_LCM_LOGGER="${SAMARA_LCM_LOGGER_EXECUTABLE}")
endif()
