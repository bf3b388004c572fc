# samara_add_test() calls for lib/sysid
samara_add_test(thrust_torque_fit_test SOURCES thrust_torque_fit_test.cc LIBS samara::sysid)
samara_add_test(motor_fit_test SOURCES motor_fit_test.cc LIBS samara::sysid)
samara_add_test(platform_drag_fit_test SOURCES platform_drag_fit_test.cc LIBS samara::sysid)
samara_add_test(lift_drag_fit_test SOURCES lift_drag_fit_test.cc LIBS samara::sysid)
samara_add_test(propeller_fit_test SOURCES propeller_fit_test.cc LIBS samara::sysid)
