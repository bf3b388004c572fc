# samara_add_test() calls for lib/report
samara_add_test(figure_test SOURCES figure_test.cc LIBS samara::report samara::png_check)
samara_add_test(html_page_test SOURCES html_page_test.cc LIBS samara::report)
samara_add_test(fit_figures_test SOURCES fit_figures_test.cc LIBS samara::report)
samara_add_test(time_series_figure_test SOURCES time_series_figure_test.cc LIBS samara::report samara::png_check)
samara_add_test(hil_figures_test SOURCES hil_figures_test.cc LIBS samara::report samara::png_check)
