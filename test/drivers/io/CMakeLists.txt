samara_add_test(net_io_test SOURCES udp_socket_test.cc tcp_test.cc LIBS samara::net_io)
samara_add_test(serial_io_test SOURCES serial_port_test.cc LIBS samara::serial_io)
