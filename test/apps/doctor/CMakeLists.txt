# `samara doctor` end to end against the emulators; the missing-route case
# runs the doctor in a network namespace of its own (unshare, ip found here,
# never on PATH at test time).
find_program(UNSHARE_EXECUTABLE unshare)
find_program(IP_EXECUTABLE ip PATHS /usr/sbin /sbin)
samara_add_test(doctor_cli_test SOURCES doctor_cli_test.cc
  LIBS samara::netft_emulator samara::odrive_emulator samara::gpd3303_emulator
       nlohmann_json::nlohmann_json fmt::fmt)
target_compile_definitions(doctor_cli_test PRIVATE
  UNSHARE_PATH="${UNSHARE_EXECUTABLE}" IP_PATH="${IP_EXECUTABLE}")
add_dependencies(doctor_cli_test samara)
