# Tests of lib/bus.
samara_add_test(lcm_bus_test SOURCES lcm_bus_test.cc LIBS samara::bus samara::lcmtypes)
samara_add_test(command_auth_test SOURCES command_auth_test.cc LIBS samara::command_auth samara::lcmtypes)
