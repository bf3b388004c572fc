# samara_add_fuzzer() calls for the CSV reader and the inputs the CLI loads
# (lib/inputs: bench CSVs, wing geometry, motor.json, prop.json, wing.json).
# Corpora: test/fuzz/corpus/csv/, csv_model_json/, csv_sysid/.
samara_add_fuzzer(csv SOURCES fuzz_csv.cc LIBS samara::common)
samara_add_fuzzer(csv_model_json SOURCES fuzz_model_json.cc LIBS samara::inputs)
# The identification inputs with their checks and ranges, through the fits.
samara_add_fuzzer(csv_sysid SOURCES fuzz_sysid_csv.cc LIBS samara::inputs)
