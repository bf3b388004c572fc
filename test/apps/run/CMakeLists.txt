# `samara run` end to end: the CLI as a subprocess (SAMARA_CLI_PATH), on a
# terminal (a pseudo-terminal) and recorded by Debian's lcm-logger.
find_program(LCM_LOGGER_EXECUTABLE lcm-logger)
if(NOT LCM_LOGGER_EXECUTABLE)
  message(WARNING "lcm-logger not found: run_cli_test skips its lcm-logger case")
  set(LCM_LOGGER_EXECUTABLE "")
endif()
samara_add_test(run_cli_test SOURCES run_cli_test.cc TIMEOUT 300
  LIBS samara::campaign samara::logio samara::lcmtypes nlohmann_json::nlohmann_json fmt::fmt util
       PkgConfig::CPP_HTTPLIB Threads::Threads)
target_compile_definitions(run_cli_test PRIVATE LCM_LOGGER_PATH="${LCM_LOGGER_EXECUTABLE}")
add_dependencies(run_cli_test samara)
