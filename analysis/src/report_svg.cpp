// SVG plots for the report and the sweep page: line plots with interval bars and grouped rate
// bars. Plain SVG text: the report must open offline in any browser with no script.
#include "sortsim/core/registry.hpp"
#include "sortsim/analysis/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

namespace sortsim::analysis::report {

std::string html_escape(const std::string& text) {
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

std::string algorithm_colour(const std::string& algorithm, size_t index) {
  // Fixed colours for the known algorithms so that every figure agrees; others from a
  // colour-blind-safe palette (Okabe & Ito 2008).
  const std::string a = canonical_name(algorithm);  // run folders of older versions say line-scan
  if (a == "none") return "#999999";
  if (a == "oracle") return "#009e73";
  if (a == "line_scan") return "#e69f00";
  if (a == "predictive_tracking") return "#0072b2";
  if (a == "gridsort") return "#d55e00";
  static const char* palette[] = {"#cc79a7", "#56b4e9", "#f0e442", "#000000", "#882255", "#44aa99"};
  return palette[index % 6];
}

namespace {

std::string f1(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", v);
  return b;
}

std::string fmt(double v, int digits = 3) {
  if (!std::isfinite(v)) return "n/a";
  char b[32];
  std::snprintf(b, sizeof b, "%.*g", digits, v);
  return b;
}

// Ticks at 1, 2 or 5 times a power of ten, about `target` of them.
std::vector<double> nice_ticks(double lo, double hi, int target = 5) {
  if (!(hi > lo)) return {lo};
  const double raw = (hi - lo) / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * mag >= raw) {
      step = m * mag;
      break;
    }
  std::vector<double> t;
  for (double v = std::ceil(lo / step - 1e-9) * step; v <= hi + step * 1e-9; v += step)
    t.push_back(std::abs(v) < step * 1e-9 ? 0.0 : v);
  return t;
}

struct Frame {
  double left = 64, right = 170, top = 34, bottom = 48;
  int w = 640, h = 360;
  double x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  double px(double x) const { return left + (x - x0) / (x1 - x0) * (w - left - right); }
  double py(double y) const { return h - bottom - (y - y0) / (y1 - y0) * (h - top - bottom); }
};

void axes(std::ostringstream& s, const Frame& f, const std::string& title, const std::string& xl,
          const std::string& yl, const std::vector<std::string>& x_categories) {
  s << "<text x=\"" << f1(f.w / 2.0 - (f.right - f.left) / 2) << "\" y=\"18\" class=\"plot-title\" "
    << "text-anchor=\"middle\">" << html_escape(title) << "</text>\n";
  const double xa = f.px(f.x0), xb = f.px(f.x1), ya = f.py(f.y0), yb = f.py(f.y1);
  s << "<rect x=\"" << f1(xa) << "\" y=\"" << f1(yb) << "\" width=\"" << f1(xb - xa) << "\" height=\""
    << f1(ya - yb) << "\" class=\"plot-area\"/>\n";
  for (double t : nice_ticks(f.y0, f.y1)) {
    const double y = f.py(t);
    s << "<line x1=\"" << f1(xa) << "\" x2=\"" << f1(xb) << "\" y1=\"" << f1(y) << "\" y2=\"" << f1(y)
      << "\" class=\"grid\"/><text x=\"" << f1(xa - 6) << "\" y=\"" << f1(y + 4)
      << "\" text-anchor=\"end\" class=\"tick\">" << fmt(t, 4) << "</text>\n";
  }
  if (!x_categories.empty()) {
    for (size_t i = 0; i < x_categories.size(); ++i)
      s << "<text x=\"" << f1(f.px(static_cast<double>(i))) << "\" y=\"" << f1(ya + 16)
        << "\" text-anchor=\"middle\" class=\"tick\">" << html_escape(x_categories[i]) << "</text>\n";
  } else {
    for (double t : nice_ticks(f.x0, f.x1, 6)) {
      const double x = f.px(t);
      s << "<line x1=\"" << f1(x) << "\" x2=\"" << f1(x) << "\" y1=\"" << f1(ya) << "\" y2=\""
        << f1(ya + 4) << "\" class=\"axis\"/><text x=\"" << f1(x) << "\" y=\"" << f1(ya + 16)
        << "\" text-anchor=\"middle\" class=\"tick\">" << fmt(t, 4) << "</text>\n";
    }
  }
  s << "<text x=\"" << f1((xa + xb) / 2) << "\" y=\"" << f1(f.h - 8.0)
    << "\" text-anchor=\"middle\" class=\"label\">" << html_escape(xl) << "</text>\n";
  s << "<text transform=\"translate(14," << f1((ya + yb) / 2) << ") rotate(-90)\" "
    << "text-anchor=\"middle\" class=\"label\">" << html_escape(yl) << "</text>\n";
}

std::string svg_open(int w, int h, const std::string& label) {
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"plot\" width=\"" << w << "\" height=\"" << h
    << "\" viewBox=\"0 0 " << w << " " << h << "\" role=\"img\" aria-label=\"" << html_escape(label)
    << "\">\n";
  return s.str();
}

}  // namespace

std::string svg_line_plot(const LinePlot& plot) {
  Frame f;
  f.w = plot.width_px;
  f.h = plot.height_px;
  f.right = plot.legend_px;
  double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin;
  double ymin = xmin, ymax = -xmin;
  for (const auto& s : plot.series)
    for (size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      xmin = std::min(xmin, s.x[i]);
      xmax = std::max(xmax, s.x[i]);
      const double lo = i < s.lo.size() && std::isfinite(s.lo[i]) ? s.lo[i] : s.y[i];
      const double hi = i < s.hi.size() && std::isfinite(s.hi[i]) ? s.hi[i] : s.y[i];
      ymin = std::min(ymin, lo);
      ymax = std::max(ymax, hi);
    }
  if (!std::isfinite(xmin)) xmin = 0, xmax = 1, ymin = 0, ymax = 1;
  if (!plot.x_tick_labels.empty()) {
    xmin = -0.5;
    xmax = plot.x_tick_labels.size() - 0.5;
  } else if (xmax == xmin) {
    xmin -= 0.5;
    xmax += 0.5;
  } else {
    const double pad = 0.04 * (xmax - xmin);
    xmin -= pad;
    xmax += pad;
  }
  if (plot.y_min) ymin = *plot.y_min;
  if (plot.y_max) ymax = *plot.y_max;
  if (!(ymax > ymin)) ymax = ymin + 1;
  f.x0 = xmin, f.x1 = xmax, f.y0 = ymin, f.y1 = ymax;

  std::ostringstream s;
  s << svg_open(f.w, f.h, plot.title);
  axes(s, f, plot.title, plot.x_label, plot.y_label, plot.x_tick_labels);
  double ly = f.top + 6;
  for (const auto& se : plot.series) {
    const std::string dash = !se.dash.empty() ? se.dash : (se.dashed ? "6,4" : "");
    const std::string dash_attr = dash.empty() ? "" : " stroke-dasharray=\"" + dash + "\"";
    if (se.band && se.lo.size() == se.x.size() && se.hi.size() == se.x.size()) {
      std::ostringstream poly;
      for (size_t i = 0; i < se.x.size(); ++i)
        if (std::isfinite(se.x[i]) && std::isfinite(se.hi[i])) poly << f1(f.px(se.x[i])) << "," << f1(f.py(se.hi[i])) << " ";
      for (size_t i = se.x.size(); i-- > 0;)
        if (std::isfinite(se.x[i]) && std::isfinite(se.lo[i])) poly << f1(f.px(se.x[i])) << "," << f1(f.py(se.lo[i])) << " ";
      s << "<polygon class=\"band\" fill=\"" << se.colour << "\" fill-opacity=\"0.08\" stroke=\"none\" points=\""
        << poly.str() << "\"/>\n";
    }
    std::ostringstream pts;
    for (size_t i = 0; i < se.x.size(); ++i)
      if (std::isfinite(se.x[i]) && std::isfinite(se.y[i]))
        pts << f1(f.px(se.x[i])) << "," << f1(f.py(se.y[i])) << " ";
    s << "<g class=\"series\"><polyline fill=\"none\" stroke=\"" << se.colour
      << "\" stroke-width=\"2\"" << dash_attr << " points=\"" << pts.str() << "\"/>\n";
    for (size_t i = 0; i < se.x.size(); ++i) {
      if (!std::isfinite(se.x[i]) || !std::isfinite(se.y[i])) continue;
      const double x = f.px(se.x[i]);
      if (!se.markers) continue;
      if (!se.band && i < se.lo.size() && i < se.hi.size() && std::isfinite(se.lo[i]) && std::isfinite(se.hi[i])) {
        const double a = f.py(se.lo[i]), b = f.py(se.hi[i]);
        s << "<path d=\"M" << f1(x) << "," << f1(a) << "V" << f1(b) << "M" << f1(x - 4) << ","
          << f1(a) << "H" << f1(x + 4) << "M" << f1(x - 4) << "," << f1(b) << "H" << f1(x + 4)
          << "\" stroke=\"" << se.colour << "\" fill=\"none\"/>\n";
      }
      if (i < se.point_labels.size())
        s << "<text x=\"" << f1(x + 5) << "\" y=\"" << f1(f.py(se.y[i]) - 5) << "\" class=\"tick\" fill=\""
          << se.colour << "\">" << html_escape(se.point_labels[i]) << "</text>\n";
      s << "<circle cx=\"" << f1(x) << "\" cy=\"" << f1(f.py(se.y[i])) << "\" r=\"3.5\" fill=\""
        << se.colour << "\"><title>" << html_escape(se.name) << ": " << fmt(se.y[i], 4);
      if (i < se.lo.size() && i < se.hi.size())
        s << " [" << fmt(se.lo[i], 4) << ", " << fmt(se.hi[i], 4) << "]";
      s << "</title></circle>\n";
    }
    s << "</g>\n";
    const double lx = f.w - f.right + 12;
    s << "<line x1=\"" << f1(lx) << "\" x2=\"" << f1(lx + 20) << "\" y1=\"" << f1(ly) << "\" y2=\""
      << f1(ly) << "\" stroke=\"" << se.colour << "\" stroke-width=\"2\"" << dash_attr << "/><text x=\"" << f1(lx + 26) << "\" y=\""
      << f1(ly + 4) << "\" class=\"legend\">" << html_escape(se.name) << "</text>\n";
    ly += 18;
  }
  s << "</svg>\n";
  return s.str();
}

std::string svg_rate_bars(const std::string& title, const std::vector<std::string>& algorithms,
                          const std::vector<RateBarGroup>& groups) {
  Frame f;
  const size_t na = std::max<size_t>(1, algorithms.size());
  f.w = static_cast<int>(std::max<size_t>(520, 200 + groups.size() * (na * 34 + 40)));
  f.h = 340;
  f.x0 = -0.5;
  f.x1 = groups.size() - 0.5;
  f.y0 = 0;
  f.y1 = 1;
  std::vector<std::string> cats;
  for (const auto& g : groups) cats.push_back(g.label);
  std::ostringstream s;
  s << svg_open(f.w, f.h, title);
  axes(s, f, title, "", "rate", cats);
  const double group_w = f.px(1) - f.px(0);
  const double bar_w = std::min(30.0, 0.8 * group_w / na);
  for (size_t g = 0; g < groups.size(); ++g) {
    for (size_t a = 0; a < algorithms.size() && a < groups[g].rates.size(); ++a) {
      const RateInterval& r = groups[g].rates[a];
      const double xc = f.px(static_cast<double>(g)) + (a - (na - 1) / 2.0) * bar_w;
      const std::string col = algorithm_colour(algorithms[a], a);
      const std::string tip = algorithms[a] + " " + groups[g].label + " = " + fmt(r.rate, 4) + " [" +
                              fmt(r.lo, 4) + ", " + fmt(r.hi, 4) + "], " + std::to_string(r.successes) +
                              "/" + std::to_string(r.trials);
      if (std::isfinite(r.rate)) {
        s << "<rect x=\"" << f1(xc - bar_w * 0.45) << "\" y=\"" << f1(f.py(r.rate)) << "\" width=\""
          << f1(bar_w * 0.9) << "\" height=\"" << f1(f.py(0) - f.py(r.rate)) << "\" fill=\"" << col
          << "\" class=\"bar\"><title>" << html_escape(tip) << "</title></rect>\n";
        const double lo = f.py(r.lo), hi = f.py(r.hi);
        s << "<path d=\"M" << f1(xc) << "," << f1(lo) << "V" << f1(hi) << "M" << f1(xc - 5) << ","
          << f1(lo) << "H" << f1(xc + 5) << "M" << f1(xc - 5) << "," << f1(hi) << "H" << f1(xc + 5)
          << "\" class=\"whisker\"/>\n";
      } else {
        s << "<text x=\"" << f1(xc) << "\" y=\"" << f1(f.py(0.02)) << "\" text-anchor=\"middle\" "
          << "class=\"tick\">n/a</text>\n";
      }
      if (a < groups[g].paper.size() && groups[g].paper[a]) {
        const double y = f.py(*groups[g].paper[a]);
        s << "<path d=\"M" << f1(xc) << "," << f1(y - 6) << "L" << f1(xc + 6) << "," << f1(y) << "L"
          << f1(xc) << "," << f1(y + 6) << "L" << f1(xc - 6) << "," << f1(y) << "Z\" class=\"paper\">"
          << "<title>paper (Table 2): " << fmt(*groups[g].paper[a], 4) << "</title></path>\n";
      }
    }
  }
  double ly = f.top + 6;
  const double lx = f.w - f.right + 12;
  for (size_t a = 0; a < algorithms.size(); ++a, ly += 18)
    s << "<rect x=\"" << f1(lx) << "\" y=\"" << f1(ly - 6) << "\" width=\"14\" height=\"12\" fill=\""
      << algorithm_colour(algorithms[a], a) << "\"/><text x=\"" << f1(lx + 20) << "\" y=\""
      << f1(ly + 4) << "\" class=\"legend\">" << html_escape(algorithms[a]) << "</text>\n";
  s << "<path d=\"M" << f1(lx + 7) << "," << f1(ly - 6) << "L" << f1(lx + 13) << "," << f1(ly) << "L"
    << f1(lx + 7) << "," << f1(ly + 6) << "L" << f1(lx + 1) << "," << f1(ly)
    << "Z\" class=\"paper\"/><text x=\"" << f1(lx + 20) << "\" y=\"" << f1(ly + 4)
    << "\" class=\"legend\">paper, Table 2</text>\n";
  s << "</svg>\n";
  return s.str();
}

}  // namespace sortsim::analysis::report
