# bench_state_hmac: what signing every state message would cost (HMAC-SHA256
# from libsodium over the real encoded messages, and CPU at 10k msgs/s);
# the figures behind docs/security.md. Built, not run by ctest.
find_package(PkgConfig REQUIRED)
pkg_check_modules(BENCH_SODIUM REQUIRED IMPORTED_TARGET libsodium)
add_executable(bench_state_hmac bench_state_hmac.cc)
target_link_libraries(bench_state_hmac PRIVATE samara::lcmtypes PkgConfig::BENCH_SODIUM
                      benchmark::benchmark Threads::Threads)
