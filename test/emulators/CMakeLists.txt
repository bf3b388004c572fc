# Device emulators: real sockets on 127.0.0.1 and pseudo-terminals, with
# fault injection. Libraries used by the driver tests; each may also build a
# standalone emulator executable for manual testing.
add_subdirectory(netft)
add_subdirectory(odrive)
add_subdirectory(gpd3303)
add_subdirectory(tachometer)
add_subdirectory(power_module)
