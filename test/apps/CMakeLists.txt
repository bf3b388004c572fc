# End-to-end tests of the samara CLI, one folder per command group, and
# cli/ for what every command shares (command line, outputs).
add_subdirectory(cli)
add_subdirectory(sysid)
add_subdirectory(cal)
add_subdirectory(drive)
add_subdirectory(logging)
add_subdirectory(reduce)
add_subdirectory(doctor)
add_subdirectory(dashboard)
add_subdirectory(design)
add_subdirectory(run)
add_subdirectory(replay)
add_subdirectory(hil)
