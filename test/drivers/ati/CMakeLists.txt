add_subdirectory(common)
add_subdirectory(daq)
add_subdirectory(netft)
