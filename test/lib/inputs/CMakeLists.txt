# samara_add_test() calls for lib/inputs
samara_add_test(inputs_bench_points_test SOURCES bench_points_test.cc LIBS samara::inputs)
samara_add_test(inputs_wing_geometry_test SOURCES wing_geometry_test.cc LIBS samara::inputs)
samara_add_test(inputs_model_files_test SOURCES model_files_test.cc LIBS samara::inputs)
