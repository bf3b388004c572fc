# samara::sysid — every identification solver. Never depends on LCM.
add_library(samara_sysid
  fit_types.cc
  lift_drag_fit.cc
  motor_fit.cc
  platform_drag_fit.cc
  propeller_fit.cc
  thrust_torque_fit.cc
)
add_library(samara::sysid ALIAS samara_sysid)
target_link_libraries(samara_sysid
  PUBLIC samara::models samara::common Eigen3::Eigen
  PRIVATE Ceres::ceres NLopt::nlopt)
