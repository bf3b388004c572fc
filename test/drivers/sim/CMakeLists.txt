samara_add_test(sim_bench_test SOURCES sim_bench_test.cc LIBS samara::sim_bench)
