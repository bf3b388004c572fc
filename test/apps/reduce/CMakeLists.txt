# End-to-end tests of `samara reduce` on logs the test writes.
samara_add_test(reduce_cli_test SOURCES reduce_cli_test.cc
  LIBS samara::logio samara::lcmtypes samara::common)
add_dependencies(reduce_cli_test samara)
