# Tests of lib/bus.
