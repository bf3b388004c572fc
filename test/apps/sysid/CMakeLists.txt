# samara_add_test() calls for apps/sysid: end-to-end tests that run the
# built `samara` CLI on files they write, and the shipped datasets checks.
add_subdirectory(${SAMARA_SOURCE_ROOT}/datasets ${CMAKE_CURRENT_BINARY_DIR}/datasets)

set(SYSID_CLI_LIBS samara::sysid samara::models samara::common nlohmann_json::nlohmann_json fmt::fmt)
samara_add_test(sysid_cli_commands_test SOURCES cli_commands_test.cc LIBS ${SYSID_CLI_LIBS})
samara_add_test(sysid_cli_bad_input_test SOURCES cli_bad_input_test.cc LIBS ${SYSID_CLI_LIBS})
samara_add_test(sysid_cli_datasets_test SOURCES cli_datasets_test.cc LIBS ${SYSID_CLI_LIBS})
samara_add_test(sysid_cli_identification_test SOURCES cli_identification_test.cc LIBS ${SYSID_CLI_LIBS})
samara_add_test(datasets_fresh_test SOURCES datasets_fresh_test.cc LIBS ${SYSID_CLI_LIBS})
target_compile_definitions(datasets_fresh_test PRIVATE
  MAKE_DATASETS_PATH="$<TARGET_FILE:make_datasets>")
foreach(t sysid_cli_commands_test sysid_cli_bad_input_test sysid_cli_datasets_test
          sysid_cli_identification_test)
  add_dependencies(${t} samara)
endforeach()
add_dependencies(datasets_fresh_test make_datasets)
