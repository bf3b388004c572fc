// The identified parameters the design depends on, by name, with their
// uncertainty (standard errors, and the covariance where the fit gave one:
// `sysid wing` writes the 4×4 of the lift/drag set).
#pragma once

#include <Eigen/Core>
#include <array>
#include <string_view>

#include "lib/design/hover.h"

namespace samara::design {

inline constexpr int kParameterCount = 10;
/// JSON keys, in the order of ParameterCovariance.
inline constexpr std::array<std::string_view, kParameterCount> kParameterNames = {
    "C_L0", "C_L1", "C_D0", "C_D1", "k_m", "R_m", "c1", "c2", "c3", "kappa_p"};
inline constexpr std::array<std::string_view, kParameterCount> kParameterUnits = {
    "", "", "", "", "V·s/rad", "Ω", "N·s²", "", "N·m·s²", ""};

using ParameterCovariance = Eigen::Matrix<double, kParameterCount, kParameterCount>;

double GetParameter(const DesignModels& models, int index);
void SetParameter(DesignModels* models, int index, double value);

/// The models and their uncertainty. Zero rows mean "known exactly".
struct IdentifiedParameters {
  DesignModels models;
  ParameterCovariance covariance = ParameterCovariance::Zero();
  double se(int index) const;
};

}  // namespace samara::design
