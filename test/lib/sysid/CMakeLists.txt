# samara_add_test() calls for lib/sysid
samara_add_test(thrust_torque_fit_test SOURCES thrust_torque_fit_test.cc LIBS samara::sysid)
samara_add_test(motor_fit_test SOURCES motor_fit_test.cc LIBS samara::sysid)
samara_add_test(platform_drag_fit_test SOURCES platform_drag_fit_test.cc LIBS samara::sysid)
samara_add_test(lift_drag_fit_test SOURCES lift_drag_fit_test.cc LIBS samara::sysid)
samara_add_test(propeller_fit_test SOURCES propeller_fit_test.cc LIBS samara::sysid)
samara_add_test(fit_types_test SOURCES fit_types_test.cc LIBS samara::sysid)
# Monte-Carlo calibration of the standard errors, every family (the
# sanitizer build runs the minimum of 40 truths per family).
samara_add_test(coverage_test SOURCES coverage_test.cc LIBS samara::sysid fmt::fmt)
if(SAMARA_SANITIZE)
  target_compile_definitions(coverage_test PRIVATE SAMARA_SANITIZE_BUILD=1)
endif()
