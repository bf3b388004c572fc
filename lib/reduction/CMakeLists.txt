# samara::reduction — averaged operating points from recorded runs (§6).
# Pure computation: no LCM, no drivers, no solvers.
add_library(samara_reduction window_reduction.cc)
add_library(samara::reduction ALIAS samara_reduction)
target_link_libraries(samara_reduction PUBLIC samara::common)
