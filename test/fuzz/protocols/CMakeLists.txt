# samara_add_test() calls for fuzz/protocols
