#include "lib/report/html_page.h"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>

#include "lib/common/file_io.h"

namespace samara::report {

std::string EscapeHtml(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string FormatEstimate(double value, double se) {
  if (!std::isfinite(value)) return "—";
  if (!(se > 0.0) || !std::isfinite(se)) return fmt::format("{:.6g}", value);
  // Decimal place of the SE's second significant digit.
  const int place = static_cast<int>(std::floor(std::log10(se))) - 1;
  if (place >= 0 || std::abs(value) >= 1e6 || std::abs(value) < 1e-4) {
    return fmt::format("{:.6g} ± {:.2g}", value, se);
  }
  return fmt::format("{:.{}f} ± {:.{}f}", value, -place, se, -place);
}

Table EstimateTable(std::string caption, const std::vector<Estimate>& estimates) {
  Table t;
  t.caption = std::move(caption);
  t.header = {"parameter", "value ± SE", "unit"};
  for (const Estimate& e : estimates)
    t.rows.push_back({e.name, FormatEstimate(e.value, e.se), e.unit});
  return t;
}

void HtmlPage::AddSources(const std::vector<std::string>& sources) {
  if (sources.empty()) return;
  body_ += "<h2>Sources</h2>\n<ul class=\"sources\">\n";
  for (const std::string& s : sources) body_ += "<li><code>" + EscapeHtml(s) + "</code></li>\n";
  body_ += "</ul>\n";
}

void HtmlPage::AddHeading(const std::string& text) {
  body_ += "<h2>" + EscapeHtml(text) + "</h2>\n";
}

void HtmlPage::AddParagraph(const std::string& text) {
  body_ += "<p>" + EscapeHtml(text) + "</p>\n";
}

void HtmlPage::AddNote(const std::string& text) {
  body_ += "<p class=\"note\">" + EscapeHtml(text) + "</p>\n";
}

void HtmlPage::AddTable(const Table& t) {
  body_ += "<table>\n";
  if (!t.caption.empty()) body_ += "<caption>" + EscapeHtml(t.caption) + "</caption>\n";
  body_ += "<tr>";
  for (const std::string& h : t.header) body_ += "<th>" + EscapeHtml(h) + "</th>";
  body_ += "</tr>\n";
  for (const auto& row : t.rows) {
    body_ += "<tr>";
    for (std::size_t i = 0; i < row.size(); ++i) {
      body_ += (i == 0 ? "<td>" : "<td class=\"num\">") + EscapeHtml(row[i]) + "</td>";
    }
    body_ += "</tr>\n";
  }
  body_ += "</table>\n";
}

void HtmlPage::AddFigure(const RenderedFigure& f, const std::string& caption) {
  body_ += fmt::format(
      "<figure><a href=\"{1}\"><img src=\"{0}\" alt=\"{2}\"></a><figcaption>{2} "
      "(<a href=\"{1}\">SVG</a>, <a href=\"{3}\">data</a>, <a href=\"{4}\">gnuplot</a>)"
      "</figcaption></figure>\n",
      EscapeHtml(f.png), EscapeHtml(f.svg), EscapeHtml(caption), EscapeHtml(f.data),
      EscapeHtml(f.script));
}

std::string HtmlPage::Render() const {
  return "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" +
         EscapeHtml(title_) +
         "</title>\n<style>\n"
         "body{font-family:sans-serif;max-width:60em;margin:2em auto;padding:0 1em;color:#222}\n"
         "table{border-collapse:collapse;margin:1em 0}\n"
         "th,td{border:1px solid #bbb;padding:.2em .6em}th{background:#eee}\n"
         "td.num{text-align:right;font-variant-numeric:tabular-nums}\n"
         "caption{font-weight:bold;text-align:left;padding:.3em 0}\n"
         "figure{margin:1em 0}img{max-width:100%}figcaption{font-size:90%;color:#444}\n"
         ".note{background:#fff3cd;border:1px solid #e0c36a;padding:.4em .6em}\n"
         "</style>\n</head>\n<body>\n<h1>" +
         EscapeHtml(title_) + "</h1>\n" + body_ + "</body>\n</html>\n";
}

Status WritePage(const HtmlPage& page, const std::string& path, ExistingOutput existing) {
  return WriteOutputFile(path, page.Render(), existing);
}

}  // namespace samara::report
