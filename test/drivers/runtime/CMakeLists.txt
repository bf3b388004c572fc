# samara_add_test() calls for drivers/runtime
