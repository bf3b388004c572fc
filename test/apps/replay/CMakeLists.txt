# `samara replay` end to end: the CLI as a subprocess (SAMARA_CLI_PATH) on
# the shipped recorded campaigns, and on a log recorded by Debian's
# lcm-logger (the tool found at configure time, never on PATH).
if(NOT LCM_LOGGER_EXECUTABLE)
  set(LCM_LOGGER_EXECUTABLE "")
endif()
samara_add_test(replay_cli_test SOURCES replay_cli_test.cc TIMEOUT 300
  LIBS samara::logio samara::lcmtypes samara::png_check nlohmann_json::nlohmann_json fmt::fmt)
# xz (Debian xz-utils) unpacks a shipped log for the bad-input cases.
find_program(SAMARA_XZ_EXECUTABLE xz REQUIRED)
target_compile_definitions(replay_cli_test PRIVATE LCM_LOGGER_PATH="${LCM_LOGGER_EXECUTABLE}"
  XZ_PATH="${SAMARA_XZ_EXECUTABLE}")
add_dependencies(replay_cli_test samara)
