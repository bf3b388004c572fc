# Byte transports used by every real backend: io/net (UDP, TCP) and
# io/serial (termios ports, line reader, pseudo-terminal pairs for emulators).
add_library(samara_io_fd unique_fd.cc)
add_library(samara::io_fd ALIAS samara_io_fd)
target_link_libraries(samara_io_fd PUBLIC samara::common PRIVATE fmt::fmt)

add_subdirectory(net)
add_subdirectory(serial)

# samara::device_node — can this account open a device node, and the fix
# when it cannot (used by `samara doctor`).
add_library(samara_device_node device_node.cc)
add_library(samara::device_node ALIAS samara_device_node)
target_link_libraries(samara_device_node PUBLIC samara::common PRIVATE fmt::fmt)
