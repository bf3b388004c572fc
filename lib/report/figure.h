// Figures for the samara reports: a small description (title, labelled
// axes with units, series of points with optional error bars or lines,
// shaded x-spans, log axes) rendered by gnuplot to PNG (pngcairo) and SVG
// side by side. The data and the gnuplot script are written beside the
// images, so every figure can be re-plotted or edited by hand.
//
// gnuplot is found at configure time (Debian gnuplot-nox); without it the
// renderer is unavailable and says so in one warning, and callers skip
// their figures. Nothing here knows of LCM or drivers.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "lib/common/file_io.h"
#include "lib/common/status.h"

namespace samara::report {

struct GnuplotInfo {
  std::string path;
  std::string version;  ///< e.g. "gnuplot 5.4 patchlevel 4"
};

/// The gnuplot found when the project was configured, if it is still
/// executable; nullopt otherwise.
std::optional<GnuplotInfo> ConfiguredGnuplot();

enum class SeriesStyle { kPoints, kLines, kLinesPoints };

/// One data series. y may hold NaN to break a line (a gap); x, y_error
/// must be finite. y_error, when not empty, has one ± half-width per point.
struct Series {
  Series() = default;
  Series(std::string label_, std::vector<double> x_ = {}, std::vector<double> y_ = {},
         SeriesStyle style_ = SeriesStyle::kLines, std::string color_ = {})
      : label(std::move(label_)),
        x(std::move(x_)),
        y(std::move(y_)),
        style(style_),
        color(std::move(color_)) {}

  std::string label;
  std::vector<double> x;
  std::vector<double> y;
  std::vector<double> y_error;
  SeriesStyle style = SeriesStyle::kLines;
  std::string color;  ///< "#rrggbb"; empty: gnuplot's own sequence
  bool dashed = false;
  double line_width = 2.0;
};

/// A shaded band over x (e.g. a stable range, a measurement window).
struct Span {
  Span() = default;
  Span(double x_min_, double x_max_, std::string label_ = {}, std::string color_ = "#2ca02c")
      : x_min(x_min_), x_max(x_max_), label(std::move(label_)), color(std::move(color_)) {}

  double x_min = 0.0;
  double x_max = 0.0;
  std::string label;
  std::string color = "#2ca02c";
};

struct Axis {
  Axis() = default;
  Axis(std::string label_, bool log_ = false) : label(std::move(label_)), log(log_) {}  // NOLINT

  std::string label;  ///< with the unit, e.g. "r (m)"
  bool log = false;
  std::optional<double> min;
  std::optional<double> max;
};

struct Figure {
  std::string title;
  Axis x;
  Axis y;
  std::vector<Series> series;
  std::vector<Span> spans;
  int width_px = 800;
  int height_px = 500;
  std::string legend = "top right";  ///< gnuplot key position; "off" hides it
};

/// OK when the figure can be drawn: at least one finite point, matching
/// sizes, positive data on log axes, sane sizes and colours.
Status ValidateFigure(const Figure& figure);

/// The files of one rendered figure, as names relative to its directory.
struct RenderedFigure {
  std::string png;
  std::string svg;
  std::string data;
  std::string script;
};

class FigureRenderer {
 public:
  /// Uses the configured gnuplot by default; pass nullopt (or a path that
  /// does not run) to render nothing.
  explicit FigureRenderer(std::optional<GnuplotInfo> gnuplot = ConfiguredGnuplot());

  bool available() const { return gnuplot_.has_value(); }
  const std::optional<GnuplotInfo>& gnuplot() const { return gnuplot_; }
  /// The one line to show the operator when figures are skipped; empty
  /// when gnuplot is available.
  std::string warning() const;

  /// Writes DIR/STEM.dat and DIR/STEM.gp and runs gnuplot for DIR/STEM.png
  /// and DIR/STEM.svg, each under a temporary name given its own when
  /// complete (lib/common PendingFile). With kRefuse an existing file is
  /// kept (FAILED_PRECONDITION "exists; pass --force", checked before
  /// anything is written, and again at each rename); with kReplace it is
  /// replaced atomically. UNAVAILABLE without gnuplot.
  Result<RenderedFigure> Render(const Figure& figure, const std::string& dir,
                                const std::string& stem,
                                ExistingOutput existing = ExistingOutput::kRefuse) const;

  /// Several figures, up to `jobs` gnuplot processes at a time; one result
  /// per figure, in order.
  std::vector<Result<RenderedFigure>> RenderAll(
      const std::vector<std::pair<std::string, Figure>>& stems_and_figures, const std::string& dir,
      ExistingOutput existing = ExistingOutput::kRefuse, int jobs = 2) const;

  /// The four files Render writes for `stem` (png, svg, data, script).
  static RenderedFigure FilesFor(const std::string& stem);

 private:
  std::optional<GnuplotInfo> gnuplot_;
};

/// The gnuplot script that draws `figure` from `data_file` into the two
/// outputs (exposed for tests).
std::string GnuplotScript(const Figure& figure, const std::string& data_file,
                          const std::string& png_file, const std::string& svg_file);
/// The data file: one block per series (x y [dy]), blocks separated by two
/// blank lines, a blank line for each NaN gap; doubles with 17 digits.
std::string GnuplotData(const Figure& figure);

}  // namespace samara::report
