# samara::test_support — tolerance helpers, the datasets path, temp dirs.
add_library(samara_test_support INTERFACE)
add_library(samara::test_support ALIAS samara_test_support)
target_include_directories(samara_test_support INTERFACE ${SAMARA_SOURCE_ROOT})
target_compile_definitions(samara_test_support INTERFACE
  SAMARA_DATASETS_DIR="${SAMARA_SOURCE_ROOT}/datasets"
  # A plain path, not $<TARGET_FILE:samara>: the generator expression would make
  # every test depend on the whole CLI. CLI tests add_dependencies(... samara).
  SAMARA_CLI_PATH="${CMAKE_BINARY_DIR}/apps/samara/samara")

# samara::png_check — the figure check of the report tests (libpng, tests only).
find_package(PNG REQUIRED)
add_library(samara_png_check INTERFACE)
add_library(samara::png_check ALIAS samara_png_check)
target_include_directories(samara_png_check INTERFACE ${SAMARA_SOURCE_ROOT})
target_link_libraries(samara_png_check INTERFACE PNG::PNG)
