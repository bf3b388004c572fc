# bench_logging: end-to-end logger throughput on loopback multicast (a
# timing harness, not run by ctest; scripts/bench-logging.sh runs it).
add_executable(bench_logging bench_logging.cc)
target_link_libraries(bench_logging PRIVATE samara::logio samara::bus samara::lcmtypes
                      samara::test_support CLI11::CLI11 fmt::fmt Threads::Threads)
add_dependencies(bench_logging samara)
# The lcm-logger found at configure time, not whatever is first on PATH.
target_compile_definitions(bench_logging PRIVATE LCM_LOGGER_PATH="${LCM_LOGGER_EXECUTABLE}")
