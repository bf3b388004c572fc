# `samara dashboard` end to end: the CLI as a subprocess (SAMARA_CLI_PATH)
# against `samara drive` of the simulated rig on host-only multicast, and
# the page in headless Chromium when the machine has it.
# lcm-logplayer as found at configure time (top-level CMakeLists.txt).
if(NOT LCM_LOGPLAYER_EXECUTABLE)
  message(FATAL_ERROR "lcm-logplayer is needed by dashboard_cli_test (Debian: liblcm-bin)")
endif()
samara_add_test(dashboard_cli_test SOURCES dashboard_cli_test.cc TIMEOUT 300
  LIBS samara::lcmtypes samara::reduction samara::sysid PkgConfig::CPP_HTTPLIB
       nlohmann_json::nlohmann_json Threads::Threads)
target_compile_definitions(dashboard_cli_test PRIVATE LCM_LOGPLAYER_PATH="${LCM_LOGPLAYER_EXECUTABLE}")
add_dependencies(dashboard_cli_test samara)

# Debian's chromium; the test skips itself (saying why) when it is absent.
find_program(CHROMIUM_EXECUTABLE NAMES chromium chromium-browser)
if(NOT CHROMIUM_EXECUTABLE)
  set(CHROMIUM_EXECUTABLE "")
  message(STATUS "chromium not found: dashboard_browser_test will skip")
endif()
find_package(PNG REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
samara_add_test(dashboard_browser_test SOURCES dashboard_browser_test.cc TIMEOUT 300
  LIBS samara::lcmtypes PkgConfig::CPP_HTTPLIB nlohmann_json::nlohmann_json PNG::PNG
       OpenSSL::Crypto Threads::Threads)
target_compile_definitions(dashboard_browser_test PRIVATE
  SAMARA_CHROMIUM_PATH="${CHROMIUM_EXECUTABLE}"
  SAMARA_SCREENSHOT_PATH="${CMAKE_CURRENT_BINARY_DIR}/dashboard_page.png")
add_dependencies(dashboard_browser_test samara)
