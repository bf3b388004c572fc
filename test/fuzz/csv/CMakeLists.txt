# samara_add_fuzzer() calls for the CSV reader and the JSON files the CLI
# reads back (motor.json, prop.json); json_output.cc writes through
# command_io.cc (WriteOutput), so both harnesses compile it too. Corpora: test/fuzz/corpus/csv/ and
# test/fuzz/corpus/csv_model_json/.
samara_add_fuzzer(csv SOURCES fuzz_csv.cc LIBS samara::common)
samara_add_fuzzer(csv_model_json
  SOURCES fuzz_model_json.cc
    ${SAMARA_SOURCE_ROOT}/apps/samara/json_output.cc
    ${SAMARA_SOURCE_ROOT}/apps/samara/sysid_inputs.cc
    ${SAMARA_SOURCE_ROOT}/apps/samara/command_io.cc
  LIBS samara::sysid samara::models samara::common nlohmann_json::nlohmann_json CLI11::CLI11)
# The identification inputs with the CLI's checks and ranges, through the
# fits (corpus test/fuzz/corpus/csv_sysid/).
samara_add_fuzzer(csv_sysid
  SOURCES fuzz_sysid_csv.cc
    ${SAMARA_SOURCE_ROOT}/apps/samara/json_output.cc
    ${SAMARA_SOURCE_ROOT}/apps/samara/sysid_inputs.cc
    ${SAMARA_SOURCE_ROOT}/apps/samara/command_io.cc
  LIBS samara::sysid samara::models samara::common nlohmann_json::nlohmann_json CLI11::CLI11)
