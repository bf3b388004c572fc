# bench_replay: how fast a recorded log is read and reduced, against the raw
# sequential read of the same file from the page cache (the `cat FILE >
# /dev/null` of issue 6). Built, not run by ctest; scripts/bench-replay.sh.
add_executable(bench_replay bench_replay.cc)
target_link_libraries(bench_replay PRIVATE samara::replay samara::logio samara::lcmtypes
  benchmark::benchmark fmt::fmt)
