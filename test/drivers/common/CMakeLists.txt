samara_add_test(driver_common_test SOURCES device_uri_test.cc backend_settings_test.cc
  LIBS samara::driver_common)
