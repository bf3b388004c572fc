# The dashboard: its HTTP request handling (a server on 127.0.0.1: run it
# in a network namespace, as scripts/fuzz.sh does) and its feeding side on
# hostile bus traffic. Seeds: test/fuzz/corpus/dashboard_http/,
# test/fuzz/corpus/dashboard_state/.
samara_add_fuzzer(dashboard_http SOURCES fuzz_dashboard_http.cc LIBS samara::dashboard)
samara_add_fuzzer(dashboard_state SOURCES fuzz_dashboard_state.cc LIBS samara::dashboard nlohmann_json::nlohmann_json)
