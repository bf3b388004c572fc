# samara::test_support — tolerance helpers, the datasets path, temp dirs.
add_library(samara_test_support INTERFACE)
add_library(samara::test_support ALIAS samara_test_support)
target_include_directories(samara_test_support INTERFACE ${SAMARA_SOURCE_ROOT})
target_compile_definitions(samara_test_support INTERFACE
  SAMARA_DATASETS_DIR="${SAMARA_SOURCE_ROOT}/datasets"
  SAMARA_CLI_PATH="$<TARGET_FILE:samara>")
