# `samara drive` end to end: the CLI as a subprocess (SAMARA_CLI_PATH).
samara_add_test(drive_cli_test SOURCES drive_cli_test.cc LIBS samara::lcmtypes samara::gpd3303_emulator)
add_dependencies(drive_cli_test samara)
