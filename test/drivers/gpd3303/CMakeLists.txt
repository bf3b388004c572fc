samara_add_test(gpd3303_protocol_test
  SOURCES protocol_test.cc
  LIBS samara::gpd3303_protocol)

samara_add_test(gpd3303_supply_test
  SOURCES gpd3303_supply_test.cc
  LIBS samara::gpd3303 samara::gpd3303_emulator)

# The dead-man supervisor: a driving process the test ends in every way.
add_executable(gpd3303_deadman_driver deadman_driver_main.cc)
target_link_libraries(gpd3303_deadman_driver PRIVATE samara::gpd3303)
target_include_directories(gpd3303_deadman_driver PRIVATE ${SAMARA_SOURCE_ROOT})
samara_add_test(gpd3303_deadman_test
  SOURCES gpd3303_deadman_test.cc
  LIBS samara::gpd3303 samara::gpd3303_emulator)
target_compile_definitions(gpd3303_deadman_test PRIVATE
  DEADMAN_DRIVER_PATH="$<TARGET_FILE:gpd3303_deadman_driver>")
add_dependencies(gpd3303_deadman_test gpd3303_deadman_driver)
