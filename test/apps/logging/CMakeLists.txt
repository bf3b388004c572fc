# samara_add_test() calls for apps/logging
