# Tests of lib/bus.
samara_add_test(lcm_bus_test SOURCES lcm_bus_test.cc LIBS samara::bus samara::lcmtypes)
