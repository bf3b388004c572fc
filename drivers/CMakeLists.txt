# drivers/: hardware abstraction. May use lib/common, lib/models (the
# simulated bench) and lib/bus (publishing); never lib/sysid.
#
#   interfaces/   sample structs, device interfaces, lifecycle state machine
#   io/           byte transports: net/ (UDP, TCP), serial/ (termios ports)
#   <device>/     one folder per instrument family, libsigrok-style:
#                 protocol.{h,cc} is pure framing/parsing tested on byte
#                 buffers; the driver adds lifecycle and settings
#   sim/          the simulated bench (sim://), driven by lib/models
#   runtime/      rig files, backend selection by URI, safety limits,
#                 watchdog, publishing on LCM (`samara drive`)
add_subdirectory(interfaces)
add_subdirectory(io)
add_subdirectory(ati_netft)
add_subdirectory(ati_daq)
add_subdirectory(odrive)
add_subdirectory(gpd3303)
add_subdirectory(tachometer)
add_subdirectory(power_module)
add_subdirectory(sim)
add_subdirectory(runtime)
