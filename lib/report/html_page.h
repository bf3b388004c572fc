// A minimal, self-contained HTML report page: title, the sources the
// results came from, tables (estimates ± SE among them), figures linked
// by relative path (PNG shown, SVG linked) and notes. No scripts, no
// external styles: the page opens from the folder it was written to.
#pragma once

#include <string>
#include <vector>

#include "lib/common/status.h"
#include "lib/report/figure.h"

namespace samara::report {

struct Table {
  std::string caption;
  std::vector<std::string> header;  ///< with units, e.g. "power (W)"
  std::vector<std::vector<std::string>> rows;
};

/// One estimate for EstimateTable; se ≤ 0 prints "—" (not estimated).
struct Estimate {
  std::string name;
  double value = 0.0;
  double se = 0.0;
  std::string unit;
};

/// "parameter | value ± SE | unit" with one significant-digit rule: the SE
/// to 2 significant digits and the value to the same decimal place.
Table EstimateTable(std::string caption, const std::vector<Estimate>& estimates);

/// "1.234 ± 0.056" (see EstimateTable).
std::string FormatEstimate(double value, double se);

class HtmlPage {
 public:
  explicit HtmlPage(std::string title) : title_(std::move(title)) {}

  void AddSources(const std::vector<std::string>& sources);
  void AddHeading(const std::string& text);
  void AddParagraph(const std::string& text);
  void AddNote(const std::string& text);  ///< highlighted (warnings, skipped figures)
  void AddTable(const Table& table);
  /// The PNG inline, linked to the SVG, with a caption.
  void AddFigure(const RenderedFigure& figure, const std::string& caption);

  std::string Render() const;

 private:
  std::string title_;
  std::string body_;
};

/// Writes the page to `path` as a new output (lib/common WriteOutputFile):
/// an existing file is kept (FAILED_PRECONDITION) with kRefuse and replaced
/// atomically with kReplace.
Status WritePage(const HtmlPage& page, const std::string& path,
                 ExistingOutput existing = ExistingOutput::kRefuse);

/// &, <, >, " and ' escaped.
std::string EscapeHtml(const std::string& text);

}  // namespace samara::report
