samara_add_test(lifecycle_device_test
  SOURCES lifecycle_device_test.cc
  LIBS samara::driver_interfaces)
