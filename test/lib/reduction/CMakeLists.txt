samara_add_test(reduction_windows_test SOURCES windows_test.cc LIBS samara::reduction)
samara_add_test(reduction_kinds_test SOURCES kinds_test.cc LIBS samara::reduction)
samara_add_test(settle_detector_test SOURCES settle_detector_test.cc LIBS samara::reduction)
samara_add_test(window_reduction_test SOURCES window_reduction_test.cc LIBS samara::reduction)
