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

# No instrument family includes a sibling (issue 8 §4): checked on the sources.
add_test(NAME driver_include_layers
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/include_layers_test.sh ${SAMARA_SOURCE_ROOT})
