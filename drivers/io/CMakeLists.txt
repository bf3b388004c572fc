add_subdirectory(net)
add_subdirectory(serial)
