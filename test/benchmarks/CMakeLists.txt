# Benchmarks (Google Benchmark or small timing harnesses). Built, not run by
# ctest; scripts/bench.sh runs them and prints the figures.
find_package(benchmark REQUIRED)
add_subdirectory(sysid)
add_subdirectory(logging)
add_subdirectory(dashboard)
add_subdirectory(design)
add_subdirectory(replay)
add_subdirectory(campaign)
add_subdirectory(security)
