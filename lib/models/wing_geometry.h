// Planform of one wing of a revolving wing pair.
#pragma once

#include <string>
#include <vector>

#include "lib/common/status.h"

namespace samara::models {

/// One flat wing: chord c(r) on [r_root, r_tip], radii from the rotation
/// axis. Either a station table (chord interpolated linearly between
/// stations; r_root/r_tip are the first/last station) or a polynomial
/// c(r) = Σ γ_i r^i (the design-optimization form, docs/models.md §8).
class WingGeometry {
 public:
  WingGeometry() = default;

  /// Validates (≥ 2 stations, r strictly increasing, r_root ≥ 0, chord ≥ 0
  /// with some positive chord, all finite) and builds a station table.
  static Result<WingGeometry> FromStations(std::string name, std::vector<double> r_m,
                                           std::vector<double> chord_m);
  /// Polynomial chord Σ gamma[i] r^i on [r_root_m, r_tip_m]; validated like
  /// FromStations (the chord is checked at 201 points for negativity).
  static Result<WingGeometry> FromPolynomial(std::string name, double r_root_m, double r_tip_m,
                                             std::vector<double> gamma);

  /// The invariants above; OK for every object built by the factories.
  Status Validate() const;

  const std::string& name() const { return name_; }
  double r_root_m() const { return r_root_m_; }
  double r_tip_m() const { return r_tip_m_; }
  double span_m() const { return r_tip_m_ - r_root_m_; }
  bool is_polynomial() const { return !gamma_.empty(); }
  /// Station table (empty for a polynomial geometry).
  const std::vector<double>& r_m() const { return r_m_; }
  const std::vector<double>& chord_m() const { return chord_m_; }
  /// Polynomial coefficients γ_0.. (empty for a station table).
  const std::vector<double>& gamma() const { return gamma_; }

  /// c(r); 0 outside [r_root, r_tip].
  double ChordAt(double r_m) const;
  /// Planform area of one wing, ∫ c dr (exact for both forms).
  double AreaM2() const;
  /// AR = (r_tip − r_root)² / ∫ c dr.
  double AspectRatio() const;
  /// Largest chord on [r_root, r_tip].
  double MaxChordM() const;

 private:
  std::string name_;
  double r_root_m_ = 0.0;
  double r_tip_m_ = 0.0;
  std::vector<double> r_m_;
  std::vector<double> chord_m_;
  std::vector<double> gamma_;
};

}  // namespace samara::models
