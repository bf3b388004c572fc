#include "lib/design/identified.h"

#include <cassert>
#include <cmath>

namespace samara::design {

namespace {
double* Slot(DesignModels* m, int index) {
  switch (index) {
    case 0:
      return &m->lift_drag.C_L0;
    case 1:
      return &m->lift_drag.C_L1;
    case 2:
      return &m->lift_drag.C_D0;
    case 3:
      return &m->lift_drag.C_D1;
    case 4:
      return &m->motor.k_m_V_s_per_rad;
    case 5:
      return &m->motor.R_m_ohm;
    case 6:
      return &m->propeller.c1;
    case 7:
      return &m->propeller.c2;
    case 8:
      return &m->propeller.c3;
    case 9:
      return &m->propeller.kappa_p;
  }
  assert(false && "parameter index out of range");
  return nullptr;
}
}  // namespace

double GetParameter(const DesignModels& models, int index) {
  DesignModels copy = models;
  return *Slot(&copy, index);
}

void SetParameter(DesignModels* models, int index, double value) { *Slot(models, index) = value; }

double IdentifiedParameters::se(int index) const {
  return std::sqrt(std::max(0.0, covariance(index, index)));
}

}  // namespace samara::design
