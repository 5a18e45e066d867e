// Sorter characteristic curves (a sweep whose first axis is feeder.mass_flow): TPR and TNR against
// the mass flow, a line per algorithm and target (reject) fraction with its 95 % band, and the
// published characteristic fit of the KIT sorter beside them.
#include "sortsim/core/config.hpp"
#include "sortsim/analysis/report.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

namespace sortsim::analysis::report {

namespace {
constexpr const char* kMassFlowKey = "feeder.mass_flow";
constexpr const char* kFractionKey = "feeder.reject_fraction";
const char* const kDashes[] = {"", "7,4", "2,3", "10,3,2,3"};

int axis_index(const SweepPlan& p, const std::string& key) {
  for (size_t k = 0; k < p.axes.size(); ++k)
    if (p.axes[k].key == key) return static_cast<int>(k);
  return -1;
}
double number(const std::string& s) {
  try {
    return std::stod(s);
  } catch (const std::exception&) {
    return std::nan("");
  }
}
}  // namespace

// The KIT-ISAS group's fit of a simulated belt sorter's TPR and TNR, quadratic in the per-class
// mass flows on the belt (qp: accept classes, qn: reject classes, g/s), from a simulation series at
// 10-410 g/s and 10-50 % reject, averaged over its steady part t = 1.5-5 s. Source: the public
// KIT-ISAS ControlledRecirculation code (MATLAB), files Kennlinie/zetaSeparation.m and
// Control/epsilonSeparation.m. Clipped to [0, 1] as there.
double kit_characteristic_tpr(double qp, double qn) {
  const double v = 0.9987 - 0.0005102 * qn - 0.0001224 * qp + 2.78e-6 * qn * qn - 5.177e-6 * qn * qp +
                   1.115e-6 * qp * qp;
  return std::clamp(v, 0.0, 1.0);
}
double kit_characteristic_tnr(double qp, double qn) {
  const double v = 0.995 - 0.000233 * qn - 0.0002466 * qp + 1.162e-6 * qn * qn - 4.867e-6 * qn * qp +
                   1.583e-6 * qp * qp;
  return std::clamp(v, 0.0, 1.0);
}

bool is_characteristic_sweep(const SweepPlan& plan) {
  return !plan.axes.empty() && plan.axes.front().key == kMassFlowKey;
}

std::vector<LinePlot> characteristic_plots(const SweepResult& r) {
  const SweepPlan& plan = r.plan;
  const int fi = axis_index(plan, kFractionKey);
  const std::vector<std::string> fractions =
      fi >= 0 ? plan.axes[fi].values : std::vector<std::string>{""};
  auto dash_of = [&](const std::string& f) {
    const size_t i = static_cast<size_t>(std::find(fractions.begin(), fractions.end(), f) - fractions.begin());
    return std::string(kDashes[i % 4]);
  };
  // One series per algorithm x fraction x the other axes' values, in the rows' order.
  std::map<std::string, std::pair<PlotSeries, PlotSeries>> series;  // name -> (TPR, TNR)
  std::vector<std::string> order;
  for (const auto& row : r.rows) {
    std::string name = row.algorithm;
    std::string fraction = fi >= 0 ? row.point[fi] : "";
    if (fi >= 0) name += ", reject " + fraction;
    for (size_t k = 1; k < plan.axes.size(); ++k)
      if (static_cast<int>(k) != fi) name += ", " + plan.axes[k].key + "=" + row.point[k];
    if (!series.count(name)) {
      order.push_back(name);
      const size_t ai = static_cast<size_t>(
          std::find(plan.algorithms.begin(), plan.algorithms.end(), row.algorithm) - plan.algorithms.begin());
      PlotSeries s = PlotSeries::named(name, algorithm_colour(row.algorithm, ai));
      s.dash = dash_of(fraction);
      s.band = true;
      series[name] = {s, s};
    }
    auto& [tpr, tnr] = series[name];
    const double x = 1e3 * number(row.point.front());
    for (auto* p : {&tpr, &tnr}) {
      const RateInterval& ri = p == &tpr ? row.tpr : row.tnr;
      p->x.push_back(x);
      p->y.push_back(ri.trials ? ri.rate : std::nan(""));
      p->lo.push_back(ri.trials ? ri.lo : std::nan(""));
      p->hi.push_back(ri.trials ? ri.hi : std::nan(""));
    }
  }
  LinePlot tpr_plot, tnr_plot;
  tpr_plot.title = "TPR against mass flow (kept accept particles)";
  tnr_plot.title = "TNR against mass flow (ejected reject particles)";
  for (auto* p : {&tpr_plot, &tnr_plot}) {
    p->x_label = "mass flow (g/s)";
    p->y_label = p == &tpr_plot ? "TPR = TP/(TP+FN)" : "TNR = TN/(TN+FP)";
    p->y_max = 1.0;
    p->width_px = 1120;
    p->height_px = 440;
    p->legend_px = 250;
  }
  for (const auto& n : order) {
    tpr_plot.series.push_back(series[n].first);
    tnr_plot.series.push_back(series[n].second);
  }
  // The KIT fit for each swept fraction, over its own range (10-410 g/s) within the sweep's.
  double x_max = 0.0;
  for (const auto& v : plan.axes.front().values) x_max = std::max(x_max, 1e3 * number(v));
  if (fi >= 0) {
    for (const auto& f : fractions) {
      const double rf = number(f);
      if (!std::isfinite(rf)) continue;
      PlotSeries a = PlotSeries::named("KIT fit, reject " + f, "#7a7a7a");
      a.dash = dash_of(f);
      a.markers = false;
      PlotSeries b = a;
      for (double m = 10.0; m <= std::min(410.0, x_max) + 1e-9; m += 5.0) {
        const double qn = rf * m, qp = (1.0 - rf) * m;
        a.x.push_back(m);
        a.y.push_back(kit_characteristic_tpr(qp, qn));
        b.x.push_back(m);
        b.y.push_back(kit_characteristic_tnr(qp, qn));
      }
      tpr_plot.series.push_back(a);
      tnr_plot.series.push_back(b);
    }
  }
  return {tpr_plot, tnr_plot};
}

std::string svg_plot_style() {
  return "svg{font-family:system-ui,sans-serif;font-size:11px}svg .plot-title{font-weight:600;font-size:13px}"
         "svg .tick{fill:#4a5568}svg .legend{fill:#1d2430}svg .plot-area{fill:#fbfcfd;stroke:#b8bfca}"
         "svg .grid{stroke:#e3e7ec}svg .axis{stroke:#4a5568}";
}

std::string characteristic_svg(const SweepResult& r) { return standalone_svg(characteristic_plots(r)); }

std::string standalone_svg(const std::vector<LinePlot>& plots) {
  int w = 0, h = 0;
  for (const auto& p : plots) {
    w = std::max(w, p.width_px);
    h += p.height_px;
  }
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << w << "\" height=\"" << h << "\" viewBox=\"0 0 "
    << w << " " << h << "\" font-family=\"sans-serif\" font-size=\"11\">\n<style>" << svg_plot_style()
    << "</style>\n<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n";
  int y = 0;
  for (const auto& p : plots) {
    std::string one = svg_line_plot(p);
    // Nested: each panel keeps its own coordinates, shifted down.
    const auto at = one.find("<svg ");
    if (at != std::string::npos) one.insert(at + 5, "y=\"" + std::to_string(y) + "\" ");
    s << one;
    y += p.height_px;
  }
  s << "</svg>\n";
  return s.str();
}

}  // namespace sortsim::analysis::report

namespace sortsim::analysis::report {

bool is_trade_off_sweep(const SweepPlan& plan) {
  if (plan.axes.empty() || is_characteristic_sweep(plan)) return false;
  for (const auto& v : plan.axes.front().values)
    if (!std::isfinite(number(v))) return false;
  return true;
}

LinePlot trade_off_plot(const SweepResult& r) {
  const SweepPlan& plan = r.plan;
  std::map<std::string, PlotSeries> series;
  std::vector<std::string> order;
  for (const auto& row : r.rows) {
    std::string name = row.algorithm;
    for (size_t k = 1; k < plan.axes.size(); ++k) name += ", " + plan.axes[k].key + "=" + row.point[k];
    if (!series.count(name)) {
      order.push_back(name);
      const size_t ai = static_cast<size_t>(
          std::find(plan.algorithms.begin(), plan.algorithms.end(), row.algorithm) - plan.algorithms.begin());
      series[name] = PlotSeries::named(name, algorithm_colour(row.algorithm, ai));
    }
    if (!row.tpr.trials || !row.tnr.trials) continue;
    PlotSeries& s = series[name];
    s.x.push_back(row.tpr.rate);
    s.y.push_back(row.tnr.rate);
    s.lo.push_back(row.tnr.lo);
    s.hi.push_back(row.tnr.hi);
    s.point_labels.push_back(row.point.front());
  }
  LinePlot p;
  p.title = "Trade-off: TNR against TPR as " + plan.axes.front().key + " varies (labels: its value)";
  p.x_label = "TPR = TP/(TP+FN) (accept particles kept)";
  p.y_label = "TNR = TN/(TN+FP)";
  p.width_px = 1000;
  p.height_px = 440;
  p.legend_px = 250;
  for (const auto& n : order) p.series.push_back(series[n]);
  return p;
}

}  // namespace sortsim::analysis::report
