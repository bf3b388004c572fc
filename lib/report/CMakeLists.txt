# samara::report — figures (gnuplot → PNG + SVG) and minimal HTML report
# pages for every command that reports (design, run, replay, hil). Knows
# nothing of LCM or drivers. gnuplot is found here, once, at configure
# time; without it the library builds and its renderer says figures are
# skipped.
find_program(SAMARA_GNUPLOT gnuplot)
set(SAMARA_GNUPLOT_VERSION "")
if(SAMARA_GNUPLOT)
  execute_process(COMMAND ${SAMARA_GNUPLOT} --version OUTPUT_VARIABLE SAMARA_GNUPLOT_VERSION
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  message(STATUS "gnuplot: ${SAMARA_GNUPLOT} (${SAMARA_GNUPLOT_VERSION})")
else()
  set(SAMARA_GNUPLOT "")
  message(WARNING "gnuplot not found (Debian: gnuplot-nox): reports will have no figures")
endif()
set(SAMARA_GNUPLOT_PATH "${SAMARA_GNUPLOT}" CACHE INTERNAL "gnuplot used by lib/report")
set(SAMARA_GNUPLOT_VERSION "${SAMARA_GNUPLOT_VERSION}" CACHE INTERNAL "its --version")

add_library(samara_report
  figure.cc
  fit_figures.cc
  html_page.cc
  time_series_figure.cc
  hil_figures.cc
)
add_library(samara::report ALIAS samara_report)
target_link_libraries(samara_report PUBLIC samara::common samara::reduction PRIVATE fmt::fmt)
target_compile_definitions(samara_report PRIVATE
  SAMARA_GNUPLOT_PATH="${SAMARA_GNUPLOT_PATH}"
  SAMARA_GNUPLOT_VERSION="${SAMARA_GNUPLOT_VERSION}")
