samara_add_test(doctor_test SOURCES doctor_test.cc LIBS samara::doctor samara::serial_io)
samara_add_test(doctor_watchdog_test SOURCES doctor_watchdog_test.cc LIBS samara::doctor)
