# The dead-man supervisor, job-control stops and the confirmed safe state,
# end to end: drive, run and hil as subprocesses (SAMARA_CLI_PATH) with their
# supply on the GPD-3303S emulator, killed, stopped and faulted mid-step.
samara_add_test(deadman_cli_test SOURCES deadman_cli_test.cc TIMEOUT 300
  LIBS samara::gpd3303_emulator)
add_dependencies(deadman_cli_test samara)
