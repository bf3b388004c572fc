# samara_add_test() calls for benchmarks/logging
