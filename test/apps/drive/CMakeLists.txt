# `samara drive` end to end: the CLI as a subprocess (SAMARA_CLI_PATH).
samara_add_test(drive_cli_test SOURCES drive_cli_test.cc LIBS samara::lcmtypes samara::gpd3303_emulator)
add_dependencies(drive_cli_test samara)

# External control on a LAN (lan_intruder_test.sh): an intruder in a second
# network namespace, and the signed Python example controller. Python with
# the PyPI lcm package runs them; without lcm they skip (exit 77).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  foreach(mode intruder controller)
    add_test(NAME DriveCli.LanExternalControl_${mode}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/lan_intruder_test.sh ${mode} $<TARGET_FILE:samara>
                     ${Python3_EXECUTABLE} ${SAMARA_LCM_PYTHON_DIR} ${SAMARA_SOURCE_ROOT}/datasets ${SAMARA_SOURCE_ROOT})
    set_tests_properties(DriveCli.LanExternalControl_${mode} PROPERTIES TIMEOUT 240 SKIP_RETURN_CODE 77)
    if(SAMARA_SANITIZE)
      # As samara_add_test does: the samara processes inherit it.
      set_tests_properties(DriveCli.LanExternalControl_${mode} PROPERTIES ENVIRONMENT
        "LSAN_OPTIONS=suppressions=${SAMARA_SOURCE_ROOT}/test/sanitizer/lsan.supp:print_suppressions=0")
    endif()
  endforeach()
endif()
add_dependencies(drive_cli_test samara_lcmtypes_python)
