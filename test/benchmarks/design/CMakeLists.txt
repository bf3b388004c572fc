# bench_design: `samara design` on datasets/design/paper.toml as a whole
# process (a timing harness, not run by ctest; scripts/bench-design.sh).
add_executable(bench_design bench_design.cc)
target_link_libraries(bench_design PRIVATE samara::test_support nlohmann_json::nlohmann_json
                      CLI11::CLI11 fmt::fmt)
add_dependencies(bench_design samara)
