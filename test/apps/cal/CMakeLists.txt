# End-to-end tests of `samara cal`.
samara_add_test(cal_cli_test SOURCES cal_cli_test.cc LIBS fmt::fmt nlohmann_json::nlohmann_json)
add_dependencies(cal_cli_test samara)
