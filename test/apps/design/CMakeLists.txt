# End-to-end tests of `samara design` (the built CLI on datasets/design).
samara_add_test(design_cli_test SOURCES design_cli_test.cc
  LIBS nlohmann_json::nlohmann_json samara::png_check TIMEOUT 300)
add_dependencies(design_cli_test samara)
samara_add_test(experiment_cli_test SOURCES experiment_cli_test.cc
  LIBS nlohmann_json::nlohmann_json samara::campaign TIMEOUT 300)
add_dependencies(experiment_cli_test samara)
