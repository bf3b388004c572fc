# make_datasets OUT_DIR: regenerates the example datasets of datasets/sysid/
# (deterministic; the datasets_fresh test checks the shipped files are its
# output). Built with the tests because it uses test/support/synthetic_bench.h.
add_executable(make_datasets tools/make_datasets.cc)
target_link_libraries(make_datasets PRIVATE samara::sysid samara::models samara::common
  nlohmann_json::nlohmann_json fmt::fmt)
target_include_directories(make_datasets PRIVATE ${SAMARA_SOURCE_ROOT})
