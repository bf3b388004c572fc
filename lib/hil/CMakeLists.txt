# samara::hil — a hardware-in-the-loop power session (docs/models.md §7) from
# its runs' windows: trials, mean ± SD power, the flight condition, sweeps
# (hil_session.h); its report page and figures (hil_report.h).
# Pure computation: no LCM, no drivers.
add_library(samara_hil hil_session.cc hil_model.cc hil_report.cc)
add_library(samara::hil ALIAS samara_hil)
target_link_libraries(samara_hil
  PUBLIC samara::common samara::models samara::campaign samara::reduction samara::report nlohmann_json::nlohmann_json
  PRIVATE fmt::fmt tomlplusplus::tomlplusplus)
