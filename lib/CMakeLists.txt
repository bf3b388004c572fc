# lib/: physics models, identification, reductions and log I/O.
# lib/models and lib/sysid know nothing of LCM or drivers; lib/bus and
# lib/logio are the LCM side.
add_subdirectory(common)
add_subdirectory(models)
add_subdirectory(sysid)
add_subdirectory(inputs)
add_subdirectory(design)
add_subdirectory(report)
add_subdirectory(reduction)
add_subdirectory(campaign)
add_subdirectory(hil)
add_subdirectory(bus)
add_subdirectory(logio)
add_subdirectory(dashboard)
add_subdirectory(replay)
