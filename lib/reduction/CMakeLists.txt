# samara::reduction — from a run's plain series to averaged operating points
# (docs/models.md §2, §4–§7): windows, bias and drift, completeness, losses and
# flags (windows.h), one reduction per campaign kind (kinds.h), and the
# settle detector the live runner calls per sample (settle_detector.h);
# window_reduction.h is the first API (wing points), kept over them for
# lib/dashboard.
# Pure computation: no LCM, no drivers, no solvers.
add_library(samara_reduction windows.cc kinds.cc settle_detector.cc window_reduction.cc)
add_library(samara::reduction ALIAS samara_reduction)
target_link_libraries(samara_reduction PUBLIC samara::common PRIVATE fmt::fmt)
