# samara::serial_io — termios serial ports, a CR/LF/CRLF line reader, and
# pseudo-terminal pairs for the emulators in test/emulators, and the dead-man
# supervisor for instruments without a watchdog of their own.
add_library(samara_serial_io
  line_splitter.cc
  pty.cc
  serial_deadman.cc
  serial_port.cc
)
add_library(samara::serial_io ALIAS samara_serial_io)
target_link_libraries(samara_serial_io PUBLIC samara::common samara::io_fd PRIVATE fmt::fmt)
