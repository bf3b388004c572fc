# samara_add_test() calls for lib/design
samara_add_test(chord_polynomial_test SOURCES chord_polynomial_test.cc LIBS samara::design)
samara_add_test(mass_model_test SOURCES mass_model_test.cc LIBS samara::design)
samara_add_test(hover_test SOURCES hover_test.cc LIBS samara::design)
samara_add_test(design_optimizer_test SOURCES optimizer_test.cc LIBS samara::design TIMEOUT 300)
samara_add_test(stability_test SOURCES stability_test.cc LIBS samara::design)
samara_add_test(design_sensitivity_test SOURCES sensitivity_test.cc LIBS samara::design TIMEOUT 300)
samara_add_test(design_settings_test SOURCES settings_test.cc LIBS samara::design)
samara_add_test(design_run_test SOURCES design_run_test.cc LIBS samara::design TIMEOUT 300)
