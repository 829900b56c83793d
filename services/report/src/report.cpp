#include "astrodeck/report/report.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>

#include "astrodeck/core/format.hpp"
#include "astrodeck/report/svg_plot.hpp"

namespace astrodeck::report {
namespace {

const char* const kStyle = R"(
body { font-family: sans-serif; margin: 24px auto; max-width: 1000px; color: #222; }
h1 { font-size: 22px; margin-bottom: 4px; }
h2 { font-size: 18px; border-bottom: 1px solid #bbb; padding-bottom: 3px; margin-top: 32px; }
h3 { font-size: 15px; margin-bottom: 6px; }
table { border-collapse: collapse; margin: 8px 0 16px 0; font-size: 13px; }
th, td { border: 1px solid #ccc; padding: 3px 8px; text-align: right; }
th { background: #eef2f7; }
td.text, th.text { text-align: left; }
.pass { color: #1e7d32; font-weight: bold; }
.fail { color: #c0392b; font-weight: bold; }
.verdict { font-size: 18px; padding: 8px 12px; display: inline-block; border: 2px solid; margin: 8px 0; }
.note { font-size: 12px; color: #555; }
svg { display: block; margin: 6px 0 14px 0; }
)";

std::string Fixed(double v, int decimals) { return FormatFixed(v, decimals); }

std::string Dms(double deg) {
  const int sign = deg < 0 ? -1 : 1;
  double a = std::abs(deg);
  int d = static_cast<int>(a);
  int m = static_cast<int>((a - d) * 60.0);
  double s = ((a - d) * 60.0 - m) * 60.0;
  if (s >= 59.995) {
    s = 0.0;
    if (++m == 60) {
      m = 0;
      ++d;
    }
  }
  char text[48];
  std::snprintf(text, sizeof text, "%s%d&deg;%02d'%05.2f\"", sign < 0 ? "-" : "", d, m, s);
  return text;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

double Rms(const std::vector<double>& v) {
  if (v.empty()) return 0.0;
  double sum = 0.0;
  for (double x : v) sum += x * x;
  return std::sqrt(sum / static_cast<double>(v.size()));
}

std::string Base64(const std::vector<unsigned char>& bytes) {
  static const char kTable[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::uint32_t b0 = bytes[i];
    const std::uint32_t b1 = i + 1 < bytes.size() ? bytes[i + 1] : 0;
    const std::uint32_t b2 = i + 2 < bytes.size() ? bytes[i + 2] : 0;
    const std::uint32_t v = (b0 << 16) | (b1 << 8) | b2;
    out += kTable[(v >> 18) & 63];
    out += kTable[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? kTable[(v >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? kTable[v & 63] : '=';
  }
  return out;
}

std::string Cell(const std::string& text, const char* cls = nullptr) {
  return cls == nullptr ? "<td>" + text + "</td>" : std::string("<td class=\"") + cls + "\">" + text + "</td>";
}

double SecondsFrom(const UtcTime& t0, const UtcTime& t) { return SecondsBetween(t0, t); }

// A chart whose y axis runs over the data (star counts, residuals, angles), not about zero.
struct LinePanel {
  std::string title;
  std::vector<SvgSeries> series;
  std::vector<double> marked_x;  // drawn as red ticks at the top (alarms, rejected frames)
};

std::string SvgLineChart(const std::string& title, const std::string& x_label, const std::vector<LinePanel>& panels) {
  const double width = 900, panel_height = 150, left = 70, right = 20, top = 50, gap = 36;
  const double height = top + static_cast<double>(panels.size()) * (panel_height + gap) + 20;
  std::ostringstream svg;
  svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\"" << height
      << "\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  svg << "<text x=\"" << left << "\" y=\"22\" font-size=\"15\">" << XmlEscape(title) << "</text>\n";
  for (std::size_t p = 0; p < panels.size(); ++p) {
    const LinePanel& panel = panels[p];
    const double y0 = top + static_cast<double>(p) * (panel_height + gap);
    double x_min = 1e300, x_max = -1e300, y_min = 1e300, y_max = -1e300;
    for (const SvgSeries& s : panel.series) {
      for (double x : s.x) x_min = std::min(x_min, x), x_max = std::max(x_max, x);
      for (double y : s.y) y_min = std::min(y_min, y), y_max = std::max(y_max, y);
    }
    if (x_min > x_max) x_min = 0, x_max = 1;
    if (y_min > y_max) y_min = 0, y_max = 1;
    if (x_max <= x_min) x_max = x_min + 1;
    const double pad = std::max(1e-9, 0.08 * (y_max - y_min));
    y_min -= pad;
    y_max += pad;
    if (y_max - y_min < 1e-6) y_max = y_min + 1;
    auto px = [&](double x) { return left + (x - x_min) / (x_max - x_min) * (width - left - right); };
    auto py = [&](double y) { return y0 + panel_height - (y - y_min) / (y_max - y_min) * panel_height; };
    svg << "<rect x=\"" << left << "\" y=\"" << y0 << "\" width=\"" << width - left - right << "\" height=\"" << panel_height
        << "\" fill=\"none\" stroke=\"#888\"/>\n";
    svg << "<text x=\"" << left << "\" y=\"" << y0 - 6 << "\">" << XmlEscape(panel.title) << "</text>\n";
    svg << "<text x=\"" << left - 6 << "\" y=\"" << SvgNumber(y0 + 12) << "\" text-anchor=\"end\">" << SvgNumber(y_max)
        << "</text>\n<text x=\"" << left - 6 << "\" y=\"" << SvgNumber(y0 + panel_height) << "\" text-anchor=\"end\">"
        << SvgNumber(y_min) << "</text>\n";
    double legend_x = width - right - 8;
    for (auto s = panel.series.rbegin(); s != panel.series.rend(); ++s) {
      if (s->x.size() == 1) {
        svg << "<circle cx=\"" << SvgNumber(px(s->x[0])) << "\" cy=\"" << SvgNumber(py(s->y[0])) << "\" r=\"3\" fill=\""
            << s->color << "\"/>\n";
      } else {
        svg << "<polyline fill=\"none\" stroke-width=\"1.2\" stroke=\"" << s->color << "\" points=\"";
        for (std::size_t i = 0; i < s->x.size() && i < s->y.size(); ++i) {
          svg << SvgNumber(px(s->x[i])) << "," << SvgNumber(py(s->y[i])) << " ";
        }
        svg << "\"/>\n";
      }
      svg << "<text x=\"" << SvgNumber(legend_x) << "\" y=\"" << y0 - 6 << "\" text-anchor=\"end\" fill=\"" << s->color
          << "\">" << XmlEscape(s->name) << "</text>\n";
      legend_x -= 12.0 + 7.0 * static_cast<double>(s->name.size());
    }
    for (double x : panel.marked_x) {
      svg << "<line x1=\"" << SvgNumber(px(x)) << "\" x2=\"" << SvgNumber(px(x)) << "\" y1=\"" << y0 << "\" y2=\""
          << y0 + 10 << "\" stroke=\"#c0392b\" stroke-width=\"2\"/>\n";
    }
    if (p + 1 == panels.size()) {
      svg << "<text x=\"" << left << "\" y=\"" << y0 + panel_height + 16 << "\">" << SvgNumber(x_min) << "</text>\n"
          << "<text x=\"" << width - right << "\" y=\"" << y0 + panel_height + 16 << "\" text-anchor=\"end\">"
          << SvgNumber(x_max) << "</text>\n<text x=\"" << width / 2 << "\" y=\"" << y0 + panel_height + 16
          << "\" text-anchor=\"middle\">" << XmlEscape(x_label) << "</text>\n";
    }
  }
  svg << "</svg>\n";
  return svg.str();
}

// A histogram of `values` (bins over [0, max]) as bars.
std::string SvgHistogram(const std::string& title, const std::string& x_label, const std::vector<double>& values) {
  const double width = 440, height = 220, left = 50, right = 16, top = 36, bottom = 36;
  const int bins = 20;
  double hi = 0.0;
  for (double v : values) hi = std::max(hi, v);
  if (hi <= 0.0) hi = 1.0;
  std::vector<int> counts(bins, 0);
  for (double v : values) counts[std::min(bins - 1, std::max(0, static_cast<int>(v / hi * bins)))]++;
  const int most = std::max(1, *std::max_element(counts.begin(), counts.end()));
  const double plot_w = width - left - right, plot_h = height - top - bottom;
  std::ostringstream svg;
  svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\"" << height
      << "\" font-family=\"sans-serif\" font-size=\"12\" style=\"display:inline-block\">\n"
      << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n<text x=\"" << left << "\" y=\"20\" font-size=\"13\">"
      << XmlEscape(title) << "</text>\n";
  for (int b = 0; b < bins; ++b) {
    const double h = plot_h * counts[b] / most;
    svg << "<rect x=\"" << SvgNumber(left + plot_w * b / bins + 1) << "\" y=\"" << SvgNumber(top + plot_h - h)
        << "\" width=\"" << SvgNumber(plot_w / bins - 2) << "\" height=\"" << SvgNumber(h) << "\" fill=\"#1f4e8c\"/>\n";
  }
  svg << "<line x1=\"" << left << "\" x2=\"" << width - right << "\" y1=\"" << top + plot_h << "\" y2=\"" << top + plot_h
      << "\" stroke=\"#444\"/>\n<text x=\"" << left << "\" y=\"" << height - 18 << "\">0</text>\n<text x=\""
      << width - right << "\" y=\"" << height - 18 << "\" text-anchor=\"end\">" << SvgNumber(hi) << "</text>\n<text x=\""
      << left + plot_w / 2 << "\" y=\"" << height - 4 << "\" text-anchor=\"middle\">" << XmlEscape(x_label)
      << "</text>\n<text x=\"" << left - 6 << "\" y=\"" << top + 10 << "\" text-anchor=\"end\">" << most
      << "</text>\n</svg>\n";
  return svg.str();
}

const char* const kColors[] = {"#e67e22", "#27ae60", "#8e44ad", "#16a085", "#d35400", "#2c3e50", "#7f8c8d", "#c0392b"};

// Fused epochs' median sigma per axis (heading, pitch, roll), fused rows only.
AngleTripleArcsec MedianFusedSigma(const std::vector<FusedRow>& rows) {
  std::vector<double> k, p, r;
  for (const FusedRow& row : rows) {
    if (row.status != "fused" || !row.ship) continue;
    k.push_back(row.sigma_arcsec.azimuth);
    p.push_back(row.sigma_arcsec.elevation);
    r.push_back(row.sigma_arcsec.roll);
  }
  return {Median(k), Median(p), Median(r)};
}

int CountStatus(const std::vector<FusedRow>& rows, const std::string& status) {
  return static_cast<int>(std::count_if(rows.begin(), rows.end(), [&](const FusedRow& r) { return r.status == status; }));
}

void Section(std::ostringstream& html, const std::string& id, const std::string& title) {
  html << "<h2 id=\"" << id << "\">" << XmlEscape(title) << "</h2>\n";
}

void SummarySection(std::ostringstream& html, const ReportInputs& in, const std::vector<Verdict>& verdicts) {
  bool all = !verdicts.empty();
  for (const Verdict& v : verdicts) all = all && v.pass;
  Section(html, "summary", "Summary");
  html << "<div class=\"verdict " << (all ? "pass" : "fail") << "\">"
       << (verdicts.empty() ? "NO VERDICT: nothing to judge" : all ? "ACCEPTED: every check passes" : "NOT ACCEPTED")
       << "</div>\n";
  html << "<table><tr><th class=\"text\">check</th><th>measured</th><th>limit</th><th>result</th></tr>\n";
  for (const Verdict& v : verdicts) {
    html << "<tr>" << Cell(XmlEscape(v.what), "text") << Cell(v.measured) << Cell(v.limit)
         << Cell(v.pass ? "pass" : "FAIL", v.pass ? "pass" : "fail") << "</tr>\n";
  }
  html << "</table>\n";
  if (!in.calibrations.empty()) {
    html << "<h3>Installation angles (R_deck_from_sensor = Ry(A) Rz(-E) Rx(-g))</h3>\n<table><tr><th "
            "class=\"text\">head</th><th class=\"text\">angle</th><th>estimate</th><th>deg</th><th>std\"</th>"
            "<th>sigma\"</th><th>eff. frames</th><th>frames used / rejected</th><th>stars</th></tr>\n";
    for (const HeadCalibration& h : in.calibrations) {
      const InstallationCalibration& c = h.calibration;
      const double deg[3] = {c.angles.azimuth_rad * kRadToDeg, c.angles.elevation_rad * kRadToDeg,
                             WrapPi(c.angles.roll_rad) * kRadToDeg};
      const double std_[3] = {c.std_arcsec.azimuth, c.std_arcsec.elevation, c.std_arcsec.roll};
      const double sig[3] = {c.sigma_arcsec.azimuth, c.sigma_arcsec.elevation, c.sigma_arcsec.roll};
      const double eff[3] = {c.effective_frames.azimuth, c.effective_frames.elevation, c.effective_frames.roll};
      const char* const names[3] = {"azimuth A", "elevation E", "roll g"};
      for (int k = 0; k < 3; ++k) {
        html << "<tr>" << (k == 0 ? "<td class=\"text\" rowspan=\"3\">" + std::string(SensorIdName(c.sensor)) + "</td>" : "")
             << Cell(names[k], "text") << Cell(Dms(deg[k])) << Cell(Fixed(deg[k], 6)) << Cell(Fixed(std_[k], 2))
             << Cell(Fixed(sig[k], 3)) << Cell(eff[k] > 0 ? Fixed(eff[k], 1) : "-")
             << (k == 0 ? "<td rowspan=\"3\">" + std::to_string(c.frames_used) + " / " + std::to_string(c.frames_rejected) +
                              "</td><td rowspan=\"3\">" + std::to_string(c.stars_used) + "</td>"
                        : "")
             << "</tr>\n";
      }
    }
    html << "</table>\n<p class=\"note\">std: scatter of the per-frame angles; sigma: 1-sigma uncertainty of the "
            "estimate (frame errors correlated in time counted through the effective frames, docs/calibration.md); "
            "the dock reference's own sigma is in the inputs below and is added by fusion.</p>\n";
  }
  if (!in.fused.empty()) {
    const AngleTripleArcsec sigma = MedianFusedSigma(in.fused);
    html << "<h3>Fused ship attitude (" << XmlEscape(in.fused_file) << ")</h3>\n<table><tr><th>epochs</th><th>fused</th>"
            "<th>one head</th><th>invalid</th><th>median sigma heading\"</th><th>pitch\"</th><th>roll\"</th></tr>\n<tr>"
         << Cell(std::to_string(in.fused.size())) << Cell(std::to_string(CountStatus(in.fused, "fused")))
         << Cell(std::to_string(CountStatus(in.fused, "single"))) << Cell(std::to_string(CountStatus(in.fused, "invalid")))
         << Cell(Fixed(sigma.azimuth, 2)) << Cell(Fixed(sigma.elevation, 2)) << Cell(Fixed(sigma.roll, 2))
         << "</tr></table>\n";
  }
}

void CalibrationPlots(std::ostringstream& html, const ReportInputs& in) {
  bool any = false;
  for (const HeadCalibration& h : in.calibrations) any = any || !h.frames.empty();
  if (!any) return;
  Section(html, "calibration", "Dock calibration: the angles per frame (as the paper's Figs. 6-8)");
  html << "<p class=\"note\">Each frame's installation angles minus the joint estimate, arcsec; shaded: 1 std of a "
          "frame; red: rejected frames.</p>\n";
  for (const HeadCalibration& h : in.calibrations) {
    if (h.frames.empty()) continue;
    const InstallationCalibration& c = h.calibration;
    SvgPanel panels[3];
    const char* const titles[3] = {"azimuth - estimate (arcsec)", "elevation - estimate (arcsec)", "roll - estimate (arcsec)"};
    const double bands[3] = {c.std_arcsec.azimuth, c.std_arcsec.elevation, c.std_arcsec.roll};
    for (int k = 0; k < 3; ++k) {
      panels[k].title = titles[k];
      panels[k].band = bands[k];
    }
    const UtcTime t0 = h.frames.front().utc;
    for (const CalibrationFrameRow& f : h.frames) {
      if (!f.angles) continue;
      const double d[3] = {WrapPi(f.angles->azimuth_rad - c.angles.azimuth_rad) * kRadToArcsec,
                           (f.angles->elevation_rad - c.angles.elevation_rad) * kRadToArcsec,
                           WrapPi(f.angles->roll_rad - c.angles.roll_rad) * kRadToArcsec};
      for (int k = 0; k < 3; ++k) {
        panels[k].x.push_back(SecondsFrom(t0, f.utc));
        panels[k].y.push_back(d[k]);
        panels[k].highlight.push_back(!f.accepted);
      }
    }
    html << "<h3>" << SensorIdName(c.sensor) << " (" << XmlEscape(h.file) << ")</h3>\n"
         << SvgStripChart(std::string(SensorIdName(c.sensor)) + ": per-frame installation about the joint estimate",
                          "seconds since the first frame", {panels[0], panels[1], panels[2]});
    std::vector<double> residuals;
    for (const CalibrationFrameRow& f : h.frames) {
      if (f.accepted) residuals.push_back(f.residual_rms_arcsec);
    }
    html << SvgHistogram(std::string(SensorIdName(c.sensor)) + " dock frames: star residual RMS", "arcsec", residuals);
  }
}

void AttitudePlots(std::ostringstream& html, const ReportInputs& in) {
  if (in.fused.empty() && in.solves.empty()) return;
  Section(html, "attitude", "Ship attitude over time: fused and each head alone");
  // About the fused median (or the first head's), arcsec: the ship's motion and the heads'
  // disagreement on one scale.
  UtcTime t0;
  bool have_t0 = false;
  ShipAttitudeAngles centre;
  std::vector<double> k, p, r;
  for (const FusedRow& row : in.fused) {
    if (!row.ship) continue;
    if (!have_t0) t0 = row.utc, have_t0 = true;
    k.push_back(row.ship->heading_rad);
    p.push_back(row.ship->pitch_rad);
    r.push_back(row.ship->roll_rad);
  }
  for (const HeadSolve& s : in.solves) {
    for (const SolveRow& row : s.rows) {
      if (!row.ship) continue;
      if (!have_t0) t0 = row.utc, have_t0 = true;
      if (in.fused.empty()) {
        k.push_back(row.ship->heading_rad);
        p.push_back(row.ship->pitch_rad);
        r.push_back(row.ship->roll_rad);
      }
    }
  }
  if (!have_t0) {
    html << "<p>No solved ship attitude in the inputs.</p>\n";
    return;
  }
  centre.heading_rad = Median(k);
  centre.pitch_rad = Median(p);
  centre.roll_rad = Median(r);
  const char* const axis[3] = {"heading", "pitch", "roll"};
  std::vector<LinePanel> panels(3);
  for (int a = 0; a < 3; ++a) panels[static_cast<std::size_t>(a)].title = std::string(axis[a]) + " - median (arcsec)";
  auto value = [](const ShipAttitudeAngles& s, int a) { return a == 0 ? s.heading_rad : a == 1 ? s.pitch_rad : s.roll_rad; };
  std::size_t color = 0;
  for (const HeadSolve& s : in.solves) {
    std::vector<SvgSeries> series(3);
    for (int a = 0; a < 3; ++a) {
      series[static_cast<std::size_t>(a)].name = SensorIdName(s.head);
      series[static_cast<std::size_t>(a)].color = kColors[color % std::size(kColors)];
    }
    for (const SolveRow& row : s.rows) {
      if (!row.ship) continue;
      for (int a = 0; a < 3; ++a) {
        series[static_cast<std::size_t>(a)].x.push_back(SecondsFrom(t0, row.utc));
        series[static_cast<std::size_t>(a)].y.push_back(WrapPi(value(*row.ship, a) - value(centre, a)) * kRadToArcsec);
      }
    }
    for (int a = 0; a < 3; ++a) panels[static_cast<std::size_t>(a)].series.push_back(series[static_cast<std::size_t>(a)]);
    ++color;
  }
  if (!in.fused.empty()) {
    std::vector<SvgSeries> series(3);
    for (int a = 0; a < 3; ++a) {
      series[static_cast<std::size_t>(a)].name = "fused";
      series[static_cast<std::size_t>(a)].color = "#1f4e8c";
    }
    for (const FusedRow& row : in.fused) {
      if (!row.ship) continue;
      for (int a = 0; a < 3; ++a) {
        series[static_cast<std::size_t>(a)].x.push_back(SecondsFrom(t0, row.utc));
        series[static_cast<std::size_t>(a)].y.push_back(WrapPi(value(*row.ship, a) - value(centre, a)) * kRadToArcsec);
      }
    }
    for (int a = 0; a < 3; ++a) panels[static_cast<std::size_t>(a)].series.push_back(series[static_cast<std::size_t>(a)]);
  }
  html << SvgLineChart("ship attitude about its median: fused and each head alone", "seconds since the first epoch", panels);
  // Each head's disagreement with the fused attitude at the fused epochs that are its own frames.
  if (!in.fused.empty() && !in.solves.empty()) {
    std::map<std::string, const FusedRow*> fused_at;
    for (const FusedRow& row : in.fused) {
      if (row.ship && row.status == "fused") fused_at[FormatIso8601Utc(row.utc, 3)] = &row;
    }
    html << "<table><tr><th class=\"text\">head alone - fused (RMS at the head's own epochs)</th><th>epochs</th>"
            "<th>heading\"</th><th>pitch\"</th><th>roll\"</th></tr>\n";
    for (const HeadSolve& s : in.solves) {
      std::vector<double> d[3];
      for (const SolveRow& row : s.rows) {
        const auto found = fused_at.find(FormatIso8601Utc(row.utc, 3));
        if (!row.ship || found == fused_at.end()) continue;
        for (int a = 0; a < 3; ++a) d[a].push_back(WrapPi(value(*row.ship, a) - value(*found->second->ship, a)) * kRadToArcsec);
      }
      html << "<tr>" << Cell(SensorIdName(s.head), "text") << Cell(std::to_string(d[0].size()));
      for (int a = 0; a < 3; ++a) html << Cell(d[a].empty() ? "-" : Fixed(Rms(d[a]), 2));
      html << "</tr>\n";
    }
    html << "</table>\n<p class=\"note\">A head exposing at other times than the epochs' head has no row of its own "
            "here (-); one head alone is weak about its own boresight, which is why the heads are fused.</p>\n";
  }
}

void StarPlots(std::ostringstream& html, const ReportInputs& in) {
  if (in.solves.empty()) return;
  Section(html, "stars", "Star counts and residuals over time");
  UtcTime t0 = in.solves.front().rows.empty() ? UtcTime{} : in.solves.front().rows.front().utc;
  for (const HeadSolve& s : in.solves) {
    LinePanel counts, residuals;
    counts.title = "identified stars per frame";
    residuals.title = "star residual RMS (arcsec)";
    SvgSeries n{SensorIdName(s.head), "#1f4e8c", {}, {}}, res{SensorIdName(s.head), "#e67e22", {}, {}};
    std::vector<double> all_residuals;
    int failed = 0;
    for (const SolveRow& row : s.rows) {
      const double t = SecondsFrom(t0, row.utc);
      n.x.push_back(t);
      n.y.push_back(row.identified);
      if (row.status != "ok") {
        counts.marked_x.push_back(t);
        ++failed;
      }
      if (row.residual_rms_arcsec) {
        res.x.push_back(t);
        res.y.push_back(*row.residual_rms_arcsec);
        all_residuals.push_back(*row.residual_rms_arcsec);
      }
    }
    counts.series.push_back(n);
    residuals.series.push_back(res);
    html << "<h3>" << SensorIdName(s.head) << " (" << XmlEscape(s.file) << "): " << s.rows.size() << " frames, " << failed
         << " not solved (red ticks)</h3>\n"
         << SvgLineChart(std::string(SensorIdName(s.head)) + ": stars and residuals", "seconds since the first frame",
                         {counts, residuals})
         << SvgHistogram(std::string(SensorIdName(s.head)) + ": star residual RMS per frame", "arcsec", all_residuals);
  }
}

void AlignmentPlot(std::ostringstream& html, const ReportInputs& in) {
  if (in.alignment.empty()) return;
  Section(html, "alignment", "Head-alignment monitor");
  std::map<std::string, LinePanel> pairs;
  const UtcTime t0 = in.alignment.front().utc;
  int alarms = 0;
  for (const AlignmentRow& row : in.alignment) {
    LinePanel& panel = pairs[row.pair];
    if (panel.series.empty()) {
      panel.title = row.pair + ": misalignment since calibration (arcsec)";
      panel.series = {{"angle", "#1f4e8c", {}, {}}, {"sigma", "#7f8c8d", {}, {}}};
    }
    const double t = SecondsFrom(t0, row.utc);
    panel.series[0].x.push_back(t);
    panel.series[0].y.push_back(row.angle_arcsec);
    panel.series[1].x.push_back(t);
    panel.series[1].y.push_back(row.sigma_arcsec);
    if (row.alarm) {
      panel.marked_x.push_back(t);
      ++alarms;
    }
  }
  std::vector<LinePanel> panels;
  for (auto& [pair, panel] : pairs) panels.push_back(panel);
  html << "<p>" << in.alignment.size() << " rows from " << XmlEscape(in.alignment_file) << "; " << alarms
       << " with the alarm raised (red ticks).</p>\n"
       << SvgLineChart("how far each head has turned against the other since calibration", "seconds since the first epoch",
                       panels);
}

void SnapshotSection(std::ostringstream& html, const ReportInputs& in) {
  if (in.snapshots.empty()) return;
  Section(html, "snapshots", "Star fields: the identified stars on the actual images");
  for (const Snapshot& s : in.snapshots) {
    html << "<h3>" << SensorIdName(s.head) << ": " << XmlEscape(s.frame) << " (" << s.stars.size() << " identified of "
         << s.detected << " detected)</h3>\n"
         << SnapshotSvg(s, 900);
  }
}

void InputsSection(std::ostringstream& html, const ReportInputs& in) {
  Section(html, "inputs", "Inputs");
  html << "<table>\n";
  for (const HeadCalibration& h : in.calibrations) {
    const InstallationCalibration& c = h.calibration;
    html << "<tr>" << Cell(std::string(SensorIdName(c.sensor)) + " calibration", "text")
         << Cell(XmlEscape(h.file) + ": reference heading " + Fixed(c.reference_attitude.heading_rad * kRadToDeg, 6) +
                     " deg, pitch " + Fixed(c.reference_attitude.pitch_rad * kRadToDeg, 6) + " deg, roll " +
                     Fixed(c.reference_attitude.roll_rad * kRadToDeg, 6) + " deg (sigma " +
                     Fixed(c.reference_sigma_heading_arcsec, 1) + "\" / " + Fixed(c.reference_sigma_level_arcsec, 1) +
                     "\"); refraction " + RefractionModelName(c.refraction_model) + "; frames " +
                     FormatIso8601Utc(c.first_utc, 1) + " to " + FormatIso8601Utc(c.last_utc, 1),
                 "text")
         << "</tr>\n";
  }
  for (const auto& [name, value] : in.inputs) {
    html << "<tr>" << Cell(XmlEscape(name), "text") << Cell(XmlEscape(value), "text") << "</tr>\n";
  }
  html << "</table>\n";
}

}  // namespace

std::vector<Verdict> Judge(const ReportInputs& in) {
  std::vector<Verdict> verdicts;
  const AcceptanceLimits& limits = in.limits;
  for (const HeadCalibration& h : in.calibrations) {
    const InstallationCalibration& c = h.calibration;
    const std::string head = SensorIdName(c.sensor);
    const double sigma[3] = {c.sigma_arcsec.azimuth, c.sigma_arcsec.elevation, c.sigma_arcsec.roll};
    const double limit[3] = {limits.installation_sigma_arcsec.azimuth, limits.installation_sigma_arcsec.elevation,
                             limits.installation_sigma_arcsec.roll};
    const char* const names[3] = {"azimuth", "elevation", "roll"};
    for (int k = 0; k < 3; ++k) {
      verdicts.push_back({head + " installation " + names[k] + " sigma", Fixed(sigma[k], 3) + "\"",
                          "&le; " + Fixed(limit[k], 2) + "\"", sigma[k] <= limit[k]});
    }
    verdicts.push_back({head + " calibration frames used", std::to_string(c.frames_used),
                        "&ge; " + std::to_string(limits.min_frames_used), c.frames_used >= limits.min_frames_used});
  }
  if (!in.fused.empty()) {
    const AngleTripleArcsec sigma = MedianFusedSigma(in.fused);
    const double values[3] = {sigma.azimuth, sigma.elevation, sigma.roll};
    const char* const names[3] = {"heading", "pitch", "roll"};
    const int fused = CountStatus(in.fused, "fused");
    for (int k = 0; k < 3; ++k) {
      verdicts.push_back({std::string("fused ") + names[k] + " sigma (median over fused epochs)",
                          fused > 0 ? Fixed(values[k], 2) + "\"" : "no fused epoch",
                          "&le; " + Fixed(limits.fused_sigma_arcsec, 1) + "\"",
                          fused > 0 && values[k] <= limits.fused_sigma_arcsec});
    }
  }
  if (!in.alignment.empty()) {
    std::set<std::string> alarmed;
    for (const AlignmentRow& row : in.alignment) {
      if (row.alarm) alarmed.insert(row.pair);
    }
    std::string pairs;
    for (const std::string& p : alarmed) pairs += (pairs.empty() ? "" : ", ") + p;
    verdicts.push_back({"head-alignment alarms", alarmed.empty() ? "none" : pairs, "none", alarmed.empty()});
  }
  return verdicts;
}

std::string SnapshotSvg(const Snapshot& snapshot, int width_px) {
  if (snapshot.image.empty()) return "<p>no image</p>\n";
  cv::Mat image;
  snapshot.image.convertTo(image, CV_32F);
  // Stretch between the median (the sky: black) and the 99.97th percentile (the stars' cores),
  // then a square root so that faint stars show beside bright ones.
  cv::Mat sorted = image.reshape(1, 1).clone();
  cv::sort(sorted, sorted, cv::SORT_EVERY_ROW | cv::SORT_ASCENDING);
  const int n = sorted.cols;
  const float lo = sorted.at<float>(0, n / 2);
  const float hi = std::max(lo + 1.0f, sorted.at<float>(0, std::clamp(n - 1 - n / 3000, 0, n - 1)));
  cv::Mat scaled = (image - lo) / (hi - lo);
  cv::threshold(scaled, scaled, 1.0, 1.0, cv::THRESH_TRUNC);
  cv::max(scaled, 0.0, scaled);
  cv::sqrt(scaled, scaled);
  const double factor = static_cast<double>(width_px) / image.cols;
  cv::Mat small;
  cv::resize(scaled, small, cv::Size(), factor, factor, cv::INTER_AREA);
  cv::Mat bytes;
  small.convertTo(bytes, CV_8U, 255.0);
  std::vector<unsigned char> png;
  cv::imencode(".png", bytes, png);
  std::ostringstream svg;
  const int height_px = small.rows;
  svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width_px << "\" height=\"" << height_px
      << "\" font-family=\"sans-serif\" font-size=\"11\">\n<image width=\"" << width_px << "\" height=\"" << height_px
      << "\" href=\"data:image/png;base64," << Base64(png) << "\"/>\n";
  for (const SnapshotStar& star : snapshot.stars) {
    const double x = (star.x_px + 0.5) * factor, y = (star.y_px + 0.5) * factor;
    const char* color = star.rejected ? "#e74c3c" : "#2ecc71";
    svg << "<circle cx=\"" << SvgNumber(x) << "\" cy=\"" << SvgNumber(y) << "\" r=\"9\" fill=\"none\" stroke=\"" << color
        << "\" stroke-width=\"1.5\"/>\n<text x=\"" << SvgNumber(x + 11) << "\" y=\"" << SvgNumber(y + 4) << "\" fill=\""
        << color << "\">HIP " << star.hip << ", V " << Fixed(star.v_mag, 1) << (star.rejected ? " (rejected)" : "")
        << "</text>\n";
  }
  svg << "</svg>\n";
  return svg.str();
}

std::string RenderReportHtml(const ReportInputs& in) {
  const std::vector<Verdict> verdicts = Judge(in);
  std::ostringstream html;
  html << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" << XmlEscape(in.title)
       << "</title>\n<style>" << kStyle << "</style>\n</head>\n<body>\n<h1>" << XmlEscape(in.title) << "</h1>\n";
  html << "<p class=\"note\">";
  for (const auto& [name, value] : in.inputs) {
    if (name == "generated" || name == "software") html << XmlEscape(name) << ": " << XmlEscape(value) << ". ";
  }
  html << "Sections: <a href=\"#summary\">summary</a>";
  for (const auto& [id, present] : std::vector<std::pair<std::string, bool>>{
           {"calibration", !in.calibrations.empty()}, {"attitude", !in.fused.empty() || !in.solves.empty()},
           {"stars", !in.solves.empty()}, {"alignment", !in.alignment.empty()}, {"snapshots", !in.snapshots.empty()},
           {"inputs", true}}) {
    if (present) html << ", <a href=\"#" << id << "\">" << id << "</a>";
  }
  html << ".</p>\n";
  SummarySection(html, in, verdicts);
  CalibrationPlots(html, in);
  AttitudePlots(html, in);
  StarPlots(html, in);
  AlignmentPlot(html, in);
  SnapshotSection(html, in);
  InputsSection(html, in);
  html << "</body>\n</html>\n";
  return html.str();
}

}  // namespace astrodeck::report
