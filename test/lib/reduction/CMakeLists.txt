samara_add_test(window_reduction_test
  SOURCES window_reduction_test.cc
  LIBS samara::reduction)
