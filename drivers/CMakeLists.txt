# drivers/: hardware abstraction. May use lib/common, lib/models (the
# simulated bench) and lib/bus (publishing); never lib/sysid.
#
#   interfaces/   sample structs, device interfaces, lifecycle state machine
#   io/           byte transports: net/ (UDP, TCP), serial/ (termios ports)
#   common/       device URIs and typo-checked settings (the rig-file key
#                 check), shared by every backend
#   <device>/     one folder per instrument family, libsigrok-style:
#                 protocol.{h,cc} is pure framing/parsing tested on byte
#                 buffers; the driver adds lifecycle and settings. A family
#                 includes only interfaces/, io/, common/ and its own
#                 folders, never a sibling family (ati/ holds common/,
#                 daq/ and netft/: the two ATI paths and what they share)
#   sim/          the simulated bench (sim://), driven by lib/models
#   runtime/      rig files, backend selection by URI, safety limits,
#                 watchdog, publishing on LCM (`samara drive`)
#   doctor/       rig bring-up checks without moving anything (`samara doctor`)
add_subdirectory(interfaces)
add_subdirectory(io)
add_subdirectory(common)
add_subdirectory(ati)
add_subdirectory(odrive)
add_subdirectory(gpd3303)
add_subdirectory(tachometer)
add_subdirectory(power_module)
add_subdirectory(sim)
add_subdirectory(runtime)
add_subdirectory(doctor)
