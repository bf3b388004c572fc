# samara_add_test() calls for lib/models
samara_add_test(gauss_legendre_test SOURCES gauss_legendre_test.cc LIBS samara::models)
samara_add_test(wing_geometry_test SOURCES wing_geometry_test.cc LIBS samara::models)
samara_add_test(lift_drag_test SOURCES lift_drag_test.cc LIBS samara::models)
samara_add_test(revolving_wing_test SOURCES revolving_wing_test.cc LIBS samara::models)
samara_add_test(propeller_test SOURCES propeller_test.cc LIBS samara::models)
samara_add_test(wing_station_test SOURCES wing_station_test.cc LIBS samara::models)
