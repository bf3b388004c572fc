# sysid_benchmark: the lift/drag fit (Ceres vs Nelder–Mead), one C_T/C_Q
# evaluation, the 95-point propeller fit. Built, not run by ctest.
add_executable(sysid_benchmark sysid_benchmark.cc)
target_link_libraries(sysid_benchmark PRIVATE samara::sysid samara::models samara::test_support
  benchmark::benchmark benchmark::benchmark_main)
