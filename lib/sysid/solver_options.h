// The Ceres settings every nonlinear fit of lib/sysid uses (private to
// lib/sysid): small dense problems, solved to tight tolerances so that the
// reported optimum and its covariance do not depend on where LM stopped.
#pragma once

#include <ceres/ceres.h>

namespace samara::sysid::internal {

inline ceres::Solver::Options TightDenseSolverOptions(int max_iterations) {
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = max_iterations;
  options.function_tolerance = 1e-12;
  options.gradient_tolerance = 1e-14;
  options.parameter_tolerance = 1e-12;
  options.logging_type = ceres::SILENT;
  return options;
}

}  // namespace samara::sysid::internal
