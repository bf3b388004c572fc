#include "lib/models/wing_geometry.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace samara::models {

Result<WingGeometry> WingGeometry::FromStations(std::string name, std::vector<double> r_m,
                                                std::vector<double> chord_m) {
  WingGeometry g;
  g.name_ = std::move(name);
  if (r_m.size() != chord_m.size()) {
    return InvalidArgumentError(fmt::format("wing '{}': {} radii but {} chords", g.name_,
                                            r_m.size(), chord_m.size()));
  }
  g.r_m_ = std::move(r_m);
  g.chord_m_ = std::move(chord_m);
  if (!g.r_m_.empty()) {
    g.r_root_m_ = g.r_m_.front();
    g.r_tip_m_ = g.r_m_.back();
  }
  SAMARA_RETURN_IF_ERROR(g.Validate());
  return g;
}

Result<WingGeometry> WingGeometry::FromPolynomial(std::string name, double r_root_m,
                                                  double r_tip_m, std::vector<double> gamma) {
  WingGeometry g;
  g.name_ = std::move(name);
  g.r_root_m_ = r_root_m;
  g.r_tip_m_ = r_tip_m;
  g.gamma_ = std::move(gamma);
  if (g.gamma_.empty()) {
    return InvalidArgumentError(fmt::format("wing '{}': empty chord polynomial", g.name_));
  }
  SAMARA_RETURN_IF_ERROR(g.Validate());
  return g;
}

Status WingGeometry::Validate() const {
  if (!std::isfinite(r_root_m_) || !std::isfinite(r_tip_m_)) {
    return InvalidArgumentError(fmt::format("wing '{}': non-finite radius", name_));
  }
  if (r_root_m_ < 0.0) {
    return OutOfRangeError(fmt::format("wing '{}': root radius {} m is negative", name_, r_root_m_));
  }
  if (is_polynomial()) {
    for (double g : gamma_) {
      if (!std::isfinite(g)) {
        return InvalidArgumentError(fmt::format("wing '{}': non-finite chord coefficient", name_));
      }
    }
    if (!(r_tip_m_ > r_root_m_)) {
      return OutOfRangeError(
          fmt::format("wing '{}': tip radius {} m not beyond root {} m", name_, r_tip_m_, r_root_m_));
    }
    bool any_positive = false;
    for (int k = 0; k <= 200; ++k) {
      const double c = ChordAt(r_root_m_ + span_m() * k / 200.0);
      if (c < 0.0) {
        return OutOfRangeError(fmt::format("wing '{}': negative chord {} m", name_, c));
      }
      any_positive |= c > 0.0;
    }
    if (!any_positive) return OutOfRangeError(fmt::format("wing '{}': zero chord", name_));
    return Status::Ok();
  }
  if (r_m_.size() < 2) {
    return InvalidArgumentError(
        fmt::format("wing '{}': needs at least 2 stations, has {}", name_, r_m_.size()));
  }
  bool any_positive = false;
  for (size_t i = 0; i < r_m_.size(); ++i) {
    if (!std::isfinite(r_m_[i]) || !std::isfinite(chord_m_[i])) {
      return InvalidArgumentError(fmt::format("wing '{}': station {} is not finite", name_, i + 1));
    }
    if (i > 0 && !(r_m_[i] > r_m_[i - 1])) {
      return OutOfRangeError(fmt::format(
          "wing '{}': radii must increase (station {}: {} m after {} m)", name_, i + 1, r_m_[i],
          r_m_[i - 1]));
    }
    if (chord_m_[i] < 0.0) {
      return OutOfRangeError(
          fmt::format("wing '{}': negative chord {} m at station {}", name_, chord_m_[i], i + 1));
    }
    any_positive |= chord_m_[i] > 0.0;
  }
  if (!any_positive) return OutOfRangeError(fmt::format("wing '{}': zero chord", name_));
  return Status::Ok();
}

double WingGeometry::ChordAt(double r) const {
  if (!(r >= r_root_m_ && r <= r_tip_m_)) return 0.0;
  if (is_polynomial()) {
    double c = 0.0;
    for (size_t i = gamma_.size(); i-- > 0;) c = c * r + gamma_[i];
    return c;
  }
  const auto it = std::upper_bound(r_m_.begin(), r_m_.end(), r);
  if (it == r_m_.end()) return chord_m_.back();
  const size_t hi = static_cast<size_t>(it - r_m_.begin());
  const size_t lo = hi - 1;
  const double t = (r - r_m_[lo]) / (r_m_[hi] - r_m_[lo]);
  return chord_m_[lo] + t * (chord_m_[hi] - chord_m_[lo]);
}

double WingGeometry::AreaM2() const {
  if (is_polynomial()) {
    auto antiderivative = [&](double r) {
      double s = 0.0, rp = r;
      for (size_t i = 0; i < gamma_.size(); ++i, rp *= r) s += gamma_[i] * rp / (i + 1.0);
      return s;
    };
    return antiderivative(r_tip_m_) - antiderivative(r_root_m_);
  }
  double area = 0.0;
  for (size_t i = 1; i < r_m_.size(); ++i) {
    area += 0.5 * (chord_m_[i] + chord_m_[i - 1]) * (r_m_[i] - r_m_[i - 1]);
  }
  return area;
}

double WingGeometry::AspectRatio() const { return span_m() * span_m() / AreaM2(); }

double WingGeometry::MaxChordM() const {
  if (!is_polynomial()) return *std::max_element(chord_m_.begin(), chord_m_.end());
  double m = 0.0;
  for (int k = 0; k <= 1000; ++k) m = std::max(m, ChordAt(r_root_m_ + span_m() * k / 1000.0));
  return m;
}

}  // namespace samara::models
