samara_add_test(doctor_test SOURCES doctor_test.cc LIBS samara::doctor samara::serial_io)
