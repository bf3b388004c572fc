# End-to-end tests of the samara CLI, one folder per command group.
add_subdirectory(sysid)
add_subdirectory(cal)
add_subdirectory(drive)
add_subdirectory(logging)
add_subdirectory(reduce)
