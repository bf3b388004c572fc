# Fuzzers of the ATI parsers and the serial line reader. Seed corpora in
# test/fuzz/corpus/NAME/.
samara_add_fuzzer(ati_netft_records SOURCES fuzz_netft_records.cc LIBS samara::ati_netft_protocol)
samara_add_fuzzer(ati_cal SOURCES fuzz_ati_cal.cc LIBS samara::ati_calibration)
# The CalFileVersion 1.0 path, structure-aware.
samara_add_fuzzer(ati_cal_v10 SOURCES fuzz_ati_cal_v10.cc LIBS samara::ati_calibration)
samara_add_fuzzer(ati_io_line_splitter SOURCES fuzz_line_splitter.cc LIBS samara::serial_io)
