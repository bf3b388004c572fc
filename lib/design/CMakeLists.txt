# samara::design — the design optimization of docs/models.md §8 (mass model,
# hover problem, NLopt solvers, sensitivity) and the passive-stability
# check of Eq. 13. Uses lib/models; knows nothing of LCM or drivers.
add_library(samara_design
  chord_polynomial.cc
  design_problem.cc
  design_report.cc
  design_run.cc
  experiment.cc
  hover.cc
  identified.cc
  mass_model.cc
  optimizer.cc
  sensitivity.cc
  settings.cc
  stability.cc
)
add_library(samara::design ALIAS samara_design)
target_link_libraries(samara_design
  PUBLIC samara::models samara::common samara::report samara::campaign Eigen3::Eigen
  PRIVATE samara::inputs
  PUBLIC nlohmann_json::nlohmann_json
  PRIVATE NLopt::nlopt fmt::fmt tomlplusplus::tomlplusplus)
