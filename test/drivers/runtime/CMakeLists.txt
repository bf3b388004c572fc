samara_add_test(driver_guards_test SOURCES guards_test.cc LIBS samara::driver_runtime)
samara_add_test(rig_file_test SOURCES rig_file_test.cc LIBS samara::driver_runtime)
samara_add_test(driver_runtime_test SOURCES runtime_test.cc LIBS samara::driver_runtime)
samara_add_test(driver_session_test SOURCES session_test.cc LIBS samara::driver_runtime)
samara_add_test(publish_alloc_test SOURCES publish_alloc_test.cc LIBS samara::driver_runtime)
samara_add_test(threaded_supply_test SOURCES threaded_supply_test.cc LIBS samara::driver_runtime)
samara_add_test(driver_safe_state_test SOURCES safe_state_test.cc LIBS samara::driver_runtime samara::odrive)

samara_add_test(campaign_runner_test SOURCES campaign_runner_test.cc
  LIBS samara::driver_runtime samara::campaign samara::logio samara::models nlohmann_json::nlohmann_json fmt::fmt
       samara::gpd3303_emulator)

samara_add_test(runtime_faults_test SOURCES runtime_faults_test.cc
  LIBS samara::driver_runtime samara::gpd3303_emulator samara::odrive_emulator fmt::fmt)
