samara_add_test(ati_calibration_test SOURCES calibration_test.cc LIBS samara::ati_calibration)
samara_add_test(ati_daq_sensor_test SOURCES daq_sensor_test.cc LIBS samara::ati_daq fmt::fmt nlohmann_json::nlohmann_json)

# The expectations of test/apps/cal come from an independent script of
# ATIDAQ's construction: its committed output must be what it prints now.
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME atidaq_reference_is_current
  COMMAND sh -c "'${Python3_EXECUTABLE}' test/drivers/ati/daq/atidaq_reference.py | cmp - test/drivers/ati/daq/atidaq_reference.json"
  WORKING_DIRECTORY ${SAMARA_SOURCE_ROOT})
