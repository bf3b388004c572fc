# bench_dashboard: `samara dashboard` under the worst bench traffic and a
# simulated run at 10x, with stream clients attached (a timing harness, not
# run by ctest; scripts/bench-dashboard.sh runs it).
add_executable(bench_dashboard bench_dashboard.cc)
target_link_libraries(bench_dashboard PRIVATE samara::bus samara::lcmtypes samara::test_support
                      PkgConfig::CPP_HTTPLIB nlohmann_json::nlohmann_json CLI11::CLI11 fmt::fmt
                      Threads::Threads)
add_dependencies(bench_dashboard samara)
