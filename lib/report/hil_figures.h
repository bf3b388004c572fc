// The figures of a HIL power session (docs/models.md §7, fig. S8B): the mean
// electrical power of each trial with its sample SD, the mean ± SD over the
// passed trials as a band (failed trials drawn apart, not averaged); and
// the power against the revolving rate (or the voltage) when the session
// swept it, with the model's prediction where the caller has one. Plain
// inputs: lib/hil fills them.
#pragma once

#include <string>
#include <vector>

#include "lib/report/figure.h"

namespace samara::report {

struct TrialPower {
  std::string label;        // "1", "2", …
  double power_W = 0.0;     // NaN: none measured
  double power_sd_W = 0.0;  // of the samples
  bool ok = true;           // failed trials are not in the mean
};

// mean_W/sd_W: over the passed trials (sd NaN with fewer than two);
// model_W: the predicted power (NaN: none); paper_W/paper_sd_W: the
// paper's 4.39 ± 0.12 W or another reference (NaN: none).
Figure PowerPerTrialFigure(const std::vector<TrialPower>& trials, double mean_W, double sd_W,
                           double model_W, double paper_W, double paper_sd_W,
                           const std::string& condition);

struct PowerPoint {
  double x = 0.0;  // revolving rate (rad/s) or voltage (V)
  double power_W = 0.0;
  double power_sd_W = 0.0;
  bool hover = false;
};

// Power against the swept quantity: measured points ± SD, the hover point
// marked, and the model's curve (x, power) when not empty.
Figure PowerSweepFigure(const std::vector<PowerPoint>& points, const std::vector<double>& model_x,
                        const std::vector<double>& model_W, const std::string& x_label,
                        const std::string& title);

}  // namespace samara::report
