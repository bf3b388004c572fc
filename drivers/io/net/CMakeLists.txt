# samara::net_io — UDP sockets, TCP client/listener and a minimal HTTP GET.
add_library(samara_net_io
  socket_address.cc
  tcp.cc
  udp_socket.cc
)
add_library(samara::net_io ALIAS samara_net_io)
target_link_libraries(samara_net_io PUBLIC samara::common samara::io_fd PRIVATE fmt::fmt)
