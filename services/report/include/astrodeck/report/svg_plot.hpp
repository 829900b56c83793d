// A small SVG strip chart for the command line's pictures and the report (no plotting library): stacked
// panels sharing an x axis, each a series of points with a zero line and a +-band.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

namespace astrodeck::report {

// A further series in a panel, drawn as a line with its name in the panel's legend.
struct SvgSeries {
  std::string name;
  std::string color;  // e.g. "#e67e22"
  std::vector<double> x;
  std::vector<double> y;
};

struct SvgPanel {
  std::string title;            // e.g. "azimuth - estimate (arcsec)"
  std::vector<double> x;        // same length as y
  std::vector<double> y;
  std::vector<bool> highlight;  // drawn in red (e.g. rejected frames); may be empty
  double band = 0.0;            // +-band drawn around zero (e.g. 1 std), 0 = none
  std::string name;             // legend entry of the points, when there are further series
  std::vector<SvgSeries> series;
};

// Text for HTML and SVG: & < > " ' escaped (titles hold file names).
inline std::string XmlEscape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

inline std::string SvgNumber(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", v);
  return text;
}

inline std::string SvgStripChart(const std::string& title, const std::string& x_label,
                                 const std::vector<SvgPanel>& panels) {
  const double width = 900, panel_height = 170, left = 70, right = 20, top = 50, gap = 36;
  const double height = top + panels.size() * (panel_height + gap) + 20;
  std::ostringstream svg;
  svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\"" << height
      << "\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  svg << "<text x=\"" << left << "\" y=\"22\" font-size=\"15\">" << XmlEscape(title) << "</text>\n";
  for (std::size_t p = 0; p < panels.size(); ++p) {
    const SvgPanel& panel = panels[p];
    const double y0 = top + p * (panel_height + gap);
    double x_min = 0, x_max = 1, y_abs = panel.band > 0 ? 1.5 * panel.band : 1e-9;
    if (!panel.x.empty()) {
      x_min = *std::min_element(panel.x.begin(), panel.x.end());
      x_max = *std::max_element(panel.x.begin(), panel.x.end());
      for (double v : panel.y) y_abs = std::max(y_abs, std::abs(v));
    }
    for (const SvgSeries& series : panel.series) {
      for (double v : series.y) y_abs = std::max(y_abs, std::abs(v));
    }
    if (x_max <= x_min) x_max = x_min + 1;
    y_abs *= 1.1;
    auto px = [&](double x) { return left + (x - x_min) / (x_max - x_min) * (width - left - right); };
    auto py = [&](double y) { return y0 + panel_height / 2 - y / y_abs * (panel_height / 2); };
    svg << "<rect x=\"" << left << "\" y=\"" << y0 << "\" width=\"" << width - left - right << "\" height=\""
        << panel_height << "\" fill=\"none\" stroke=\"#888\"/>\n";
    if (panel.band > 0) {
      svg << "<rect x=\"" << left << "\" y=\"" << SvgNumber(py(panel.band)) << "\" width=\"" << width - left - right
          << "\" height=\"" << SvgNumber(py(-panel.band) - py(panel.band)) << "\" fill=\"#dde8f5\"/>\n";
    }
    svg << "<line x1=\"" << left << "\" x2=\"" << width - right << "\" y1=\"" << SvgNumber(py(0)) << "\" y2=\""
        << SvgNumber(py(0)) << "\" stroke=\"#444\"/>\n";
    svg << "<text x=\"" << left << "\" y=\"" << y0 - 6 << "\">" << XmlEscape(panel.title) << "</text>\n";
    svg << "<text x=\"" << left - 6 << "\" y=\"" << SvgNumber(py(y_abs) + 12) << "\" text-anchor=\"end\">"
        << SvgNumber(y_abs) << "</text>\n";
    svg << "<text x=\"" << left - 6 << "\" y=\"" << SvgNumber(py(-y_abs)) << "\" text-anchor=\"end\">"
        << SvgNumber(-y_abs) << "</text>\n";
    for (std::size_t i = 0; i < panel.x.size() && i < panel.y.size(); ++i) {
      const bool red = i < panel.highlight.size() && panel.highlight[i];
      svg << "<circle cx=\"" << SvgNumber(px(panel.x[i])) << "\" cy=\"" << SvgNumber(py(panel.y[i]))
          << "\" r=\"2.5\" fill=\"" << (red ? "#c0392b" : "#1f4e8c") << "\"/>\n";
    }
    double legend_x = width - right - 8;
    for (auto series = panel.series.rbegin(); series != panel.series.rend(); ++series) {
      svg << "<polyline fill=\"none\" stroke-width=\"1.2\" stroke=\"" << series->color << "\" points=\"";
      for (std::size_t i = 0; i < series->x.size() && i < series->y.size(); ++i) {
        svg << SvgNumber(px(series->x[i])) << "," << SvgNumber(py(series->y[i])) << " ";
      }
      svg << "\"/>\n<text x=\"" << SvgNumber(legend_x) << "\" y=\"" << y0 - 6 << "\" text-anchor=\"end\" fill=\""
          << series->color << "\">" << XmlEscape(series->name) << "</text>\n";
      legend_x -= 12.0 + 7.0 * static_cast<double>(series->name.size());
    }
    if (!panel.series.empty() && !panel.name.empty()) {
      svg << "<text x=\"" << SvgNumber(legend_x) << "\" y=\"" << y0 - 6 << "\" text-anchor=\"end\" fill=\"#1f4e8c\">"
          << XmlEscape(panel.name) << "</text>\n";
    }
    if (p + 1 == panels.size()) {
      svg << "<text x=\"" << left << "\" y=\"" << y0 + panel_height + 16 << "\">" << SvgNumber(x_min) << "</text>\n";
      svg << "<text x=\"" << width - right << "\" y=\"" << y0 + panel_height + 16 << "\" text-anchor=\"end\">"
          << SvgNumber(x_max) << "</text>\n";
      svg << "<text x=\"" << width / 2 << "\" y=\"" << y0 + panel_height + 16 << "\" text-anchor=\"middle\">" << XmlEscape(x_label)
          << "</text>\n";
    }
  }
  svg << "</svg>\n";
  return svg.str();
}

}  // namespace astrodeck::report
