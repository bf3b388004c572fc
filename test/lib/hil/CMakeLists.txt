samara_add_test(hil_session_test SOURCES hil_session_test.cc LIBS samara::hil)
samara_add_test(hil_model_test SOURCES hil_model_test.cc LIBS samara::hil samara::models)
