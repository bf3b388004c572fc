# The replay path (lib/replay: a log read into runs, reduced to points).
# Seeds: test/fuzz/corpus/replay_log/ (a short simulated tare run recorded
# by samara run, the same run as lcm-logger recorded it).
samara_add_fuzzer(replay_log SOURCES fuzz_replay_log.cc LIBS samara::replay samara::logio)
