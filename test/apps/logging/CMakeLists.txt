# End-to-end tests of `samara log` and `samara export` (subprocesses).
samara_add_test(log_cli_test SOURCES log_cli_test.cc
  LIBS samara::logio samara::lcmtypes samara::bus)
add_dependencies(log_cli_test samara)
