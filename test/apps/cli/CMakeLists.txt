# End-to-end tests of what every `samara` command shares: the command line
# (usage errors with suggestions, help, exit codes) and its outputs (never
# over an input or an existing file without --force).
samara_add_test(cli_usage_test SOURCES cli_usage_test.cc LIBS nlohmann_json::nlohmann_json fmt::fmt)
samara_add_test(cli_outputs_test SOURCES cli_outputs_test.cc
  LIBS samara::logio samara::lcmtypes samara::common nlohmann_json::nlohmann_json fmt::fmt)
samara_add_test(cli_tables_test SOURCES cli_tables_test.cc LIBS nlohmann_json::nlohmann_json fmt::fmt)
foreach(t cli_usage_test cli_outputs_test cli_tables_test)
  add_dependencies(${t} samara)
endforeach()
