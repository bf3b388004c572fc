# drivers/: hardware abstraction. May use lib/common and lib/models (the
# simulated bench); never lib/sysid.
add_subdirectory(interfaces)
add_subdirectory(protocols)
add_subdirectory(io)
add_subdirectory(sim)
add_subdirectory(real)
add_subdirectory(runtime)
