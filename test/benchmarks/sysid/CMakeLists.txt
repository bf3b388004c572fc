# sysid_benchmark: the lift/drag fit (Ceres vs Nelder–Mead), one C_T/C_Q
# evaluation, the 95-point propeller fit. Built, not run by ctest.
add_executable(sysid_benchmark sysid_benchmark.cc)
target_link_libraries(sysid_benchmark PRIVATE samara::sysid samara::models samara::test_support
  benchmark::benchmark benchmark::benchmark_main)

# sysid_coverage: Monte-Carlo calibration of the standard errors, 200 fresh
# truths per family (the README's coverage table). Built, not run by ctest;
# test/lib/sysid/coverage_test.cc is the ctest version with fewer truths.
add_executable(sysid_coverage sysid_coverage.cc)
target_link_libraries(sysid_coverage PRIVATE samara::sysid samara::models samara::test_support
  fmt::fmt Threads::Threads)

# wing_problems: random `sysid wing` inputs for the whole-process timing
# against the scipy reference (compare_scipy.sh, scipy_lift_drag.py).
add_executable(wing_problems wing_problems.cc)
target_link_libraries(wing_problems PRIVATE samara::sysid samara::models samara::common
  samara::test_support fmt::fmt nlohmann_json::nlohmann_json)
