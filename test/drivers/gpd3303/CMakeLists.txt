samara_add_test(gpd3303_protocol_test
  SOURCES protocol_test.cc
  LIBS samara::gpd3303_protocol)

samara_add_test(gpd3303_supply_test
  SOURCES gpd3303_supply_test.cc
  LIBS samara::gpd3303 samara::gpd3303_emulator)
