# Tests of lib/dashboard: the rolling state and live estimates fed
# in-process, the rig geometry, and the HTTP server on 127.0.0.1.
samara_add_test(live_estimates_test SOURCES live_estimates_test.cc LIBS samara::dashboard)
samara_add_test(rig_geometry_test SOURCES rig_geometry_test.cc LIBS samara::dashboard)
samara_add_test(dashboard_state_test SOURCES dashboard_state_test.cc
  LIBS samara::dashboard nlohmann_json::nlohmann_json)
samara_add_test(dashboard_server_test SOURCES dashboard_server_test.cc
  LIBS samara::dashboard PkgConfig::CPP_HTTPLIB nlohmann_json::nlohmann_json Threads::Threads)
target_compile_definitions(dashboard_server_test PRIVATE SAMARA_CHARTJS_FILE="${SAMARA_CHARTJS}")
