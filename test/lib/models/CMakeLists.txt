# samara_add_test() calls for lib/models
