# samara::models — the physics: revolving wings (BEMT with swirl and tip
# loss), DC motor, motor-driven propeller. Templated on the scalar so
# lib/sysid can differentiate through them with ceres::Jet.
add_library(samara_models
  gauss_legendre.cc
  lift_drag.cc
  propeller.cc
  revolving_wing.cc
  wing_geometry.cc
  wing_station.cc
  dc_motor.cc
)
add_library(samara::models ALIAS samara_models)
target_link_libraries(samara_models
  PUBLIC samara::common Eigen3::Eigen Ceres::ceres)
