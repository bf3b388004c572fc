# `samara hil` end to end: the CLI as a subprocess (SAMARA_CLI_PATH) on the
# simulated bench, its logs read back with lib/replay, its figures checked
# (test/support/png_check.h), and the report page screenshot in headless
# Chromium when the machine has it.
find_package(PNG REQUIRED)
samara_add_test(hil_cli_test SOURCES hil_cli_test.cc TIMEOUT 300
  LIBS samara::replay samara::models samara::report nlohmann_json::nlohmann_json
       tomlplusplus::tomlplusplus PNG::PNG fmt::fmt)
add_dependencies(hil_cli_test samara)

# Debian's chromium; the test skips itself (saying why) when it is absent.
find_program(SAMARA_HIL_CHROMIUM NAMES chromium chromium-browser)
if(NOT SAMARA_HIL_CHROMIUM)
  set(SAMARA_HIL_CHROMIUM "")
  message(STATUS "chromium not found: hil_report_browser_test will skip")
endif()
samara_add_test(hil_report_browser_test SOURCES hil_report_browser_test.cc TIMEOUT 300
  LIBS PNG::PNG nlohmann_json::nlohmann_json)
target_compile_definitions(hil_report_browser_test PRIVATE
  SAMARA_CHROMIUM_PATH="${SAMARA_HIL_CHROMIUM}"
  SAMARA_SCREENSHOT_PATH="${CMAKE_CURRENT_BINARY_DIR}/hil_report_page.png")
add_dependencies(hil_report_browser_test samara)
