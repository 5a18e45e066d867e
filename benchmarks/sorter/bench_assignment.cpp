// Association speed of predictive tracking with n = 100, 400, 1,000 and 2,000 simultaneous tracks
// spread over the paper's 0.18 m x 0.129 m view (S2 holds several hundred particles in view), with
// the tracker's own gating (Kalman innovation covariances, chi^2 gate, spatial grid). JSON lines:
//   tracker_association_ms_*         : MultiTargetTracker::step's gating + cost build + solve,
//                                      per frame, in steady state (tracks born and leaving);
//   solve_ms                         : the sparse solver alone on one gated problem, with the peer
//                                      a dense O(n^3) Hungarian (textbook potentials version) on
//                                      the same n x (m + n) matrix (forbidden entries = 1e9);
//                                      the paper quotes several ms on a GPU for n ~ 400.
// Goal: n = 400 under 1 ms. SORTSIM_BENCH_QUICK=1: fewer frames, peer only up to 400.
#include "sortsim/core/rng.hpp"
#include "sortsim/tracking/assignment.hpp"
#include "sortsim/tracking/kalman.hpp"
#include "sortsim/tracking/tracker.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>
#include <vector>

using namespace sortsim;
using namespace sortsim::tracking;

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// The size is part of the metric's name: benchmarks/run takes the median per (bench, metric), so
// figures of different sizes under one name would be pooled.
void line(const char* metric, int n, double value, const char* unit, const char* peer = nullptr,
          double peer_value = 0.0, const std::string& extra = "") {
  const std::string named = std::string(metric) + "_n" + std::to_string(n);
  metric = named.c_str();
  if (peer)
    std::printf(
        "{\"bench\": \"sorter_assignment\", \"metric\": \"%s\", \"value\": %.6g, \"unit\": \"%s\", "
        "\"peer\": \"%s\", \"peer_value\": %.6g, \"ratio\": %.6g, \"tracks\": %d%s}\n",
        metric, value, unit, peer, peer_value, peer_value / value, n, extra.c_str());
  else
    std::printf(
        "{\"bench\": \"sorter_assignment\", \"metric\": \"%s\", \"value\": %.6g, \"unit\": \"%s\", "
        "\"peer\": null, \"peer_value\": null, \"ratio\": null, \"tracks\": %d%s}\n",
        metric, value, unit, n, extra.c_str());
  std::fflush(stdout);
}

ImageGeometry paper_image() {
  ImageGeometry g;
  g.width_px = 408;
  g.height_px = 293;
  g.x_first = -0.0436 - 0.129;
  g.x_last = -0.0436;
  g.y_first = -0.09;
  g.y_last = 0.09;
  return g;
}

// n particles in view at any time: uniform over the view, 1.1 m/s +- 0.02 along, +- 0.01 across,
// a small random acceleration; one leaving at the downstream edge is replaced by a new one entering.
struct Stream {
  struct P {
    double x, y, vx, vy;
  };
  std::vector<P> p;
  Rng rng;
  ImageGeometry g;
  Stream(int n, const ImageGeometry& geo) : rng(42, 6), g(geo) {
    for (int i = 0; i < n; ++i) p.push_back(spawn(rng.uniform(g.x_first + 0.004, g.x_last - 0.004)));
  }
  P spawn(double x) {
    return {x, rng.uniform(g.y_first + 0.004, g.y_last - 0.004), 1.1 + rng.normal(0, 0.02),
            rng.normal(0, 0.01)};
  }
  void advance(double T) {
    for (auto& q : p) {
      q.vx += rng.normal(0, 0.002);
      q.vy += rng.normal(0, 0.002);
      q.x += q.vx * T;
      q.y += q.vy * T;
      if (q.x > g.x_last - 0.004) q = spawn(g.x_first + 0.004 + rng.uniform(0, 1.1 * T));
    }
  }
  void detections(std::vector<Detection>& out, double sd) {
    out.clear();
    for (const auto& q : p) {
      Detection d;
      d.x = q.x + rng.normal(0, sd);
      d.y = q.y + rng.normal(0, sd);
      d.row_px = g.row_of_x(d.x);
      d.col_px = g.col_of_y(d.y);
      d.row_min_px = 10;
      d.row_max_px = 20;  // whole in view: the tracker does not drop it as clipped
      d.length = d.width = 0.006;
      d.class_index = 0;
      out.push_back(d);
    }
  }
};

double hungarian_dense(const std::vector<double>& a, int n, int m) {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> u(n + 1, 0), v(m + 1, 0), minv(m + 1);
  std::vector<int> p(m + 1, 0), way(m + 1, 0);
  std::vector<char> used(m + 1);
  for (int i = 1; i <= n; ++i) {
    p[0] = i;
    int j0 = 0;
    std::fill(minv.begin(), minv.end(), inf);
    std::fill(used.begin(), used.end(), 0);
    do {
      used[j0] = 1;
      const int i0 = p[j0];
      double delta = inf;
      int j1 = 0;
      const double* row = &a[std::size_t(i0 - 1) * m];
      for (int j = 1; j <= m; ++j)
        if (!used[j]) {
          const double cur = row[j - 1] - u[i0] - v[j];
          if (cur < minv[j]) minv[j] = cur, way[j] = j0;
          if (minv[j] < delta) delta = minv[j], j1 = j;
        }
      for (int j = 0; j <= m; ++j)
        if (used[j])
          u[p[j]] += delta, v[j] -= delta;
        else
          minv[j] -= delta;
      j0 = j1;
    } while (p[j0] != 0);
    do {
      const int j1 = way[j0];
      p[j0] = p[j1];
      j0 = j1;
    } while (j0);
  }
  double total = 0.0;
  for (int j = 1; j <= m; ++j)
    if (p[j]) total += a[std::size_t(p[j] - 1) * m + j - 1];
  return total;
}

}  // namespace

int main() {
  const bool quick = std::getenv("SORTSIM_BENCH_QUICK") != nullptr;
  const ImageGeometry g = paper_image();
  const double T = 0.005;
  TrackerSettings ts;  // the defaults a run uses
  for (int n : {100, 400, 1000, 2000}) {
    // Tracker in steady state.
    Stream s(n, g);
    MultiTargetTracker tracker(ts, g, 1.1, T, 2);
    std::vector<Detection> det;
    const int warm = 30, frames = quick ? 60 : 300;
    double t = 0.0;
    for (int k = 0; k < warm; ++k, t += T) {
      s.detections(det, 0.0003);
      tracker.step(t, det);
      s.advance(T);
    }
    std::vector<double> per_frame;
    double tracks = 0.0;
    for (int k = 0; k < frames; ++k, t += T) {
      s.detections(det, 0.0003);
      const double before = tracker.timings().assignment_seconds_total;
      tracker.step(t, det);
      per_frame.push_back(tracker.timings().assignment_seconds_total - before);
      tracks += double(tracker.tracks().size()) / frames;
      s.advance(T);
    }
    std::sort(per_frame.begin(), per_frame.end());
    double mean = 0.0;
    for (double x : per_frame) mean += x / per_frame.size();
    const auto& st = tracker.statistics();
    const std::string extra =
        ", \"tracks_mean\": " + std::to_string(tracks) +
        ", \"gated_pairs_per_frame\": " +
        std::to_string(double(st.gated_pairs) / double(st.frames)) +
        ", \"associated_share\": " +
        std::to_string(double(st.associations) / double(std::max<long long>(1, st.detections)));
    line("tracker_association_ms_mean", n, 1e3 * mean, "ms", nullptr, 0.0, extra);
    // Median and 90th percentile: on a shared 2-core machine the top percent is other processes.
    line("tracker_association_ms_median", n, 1e3 * per_frame[per_frame.size() / 2], "ms");
    line("tracker_association_ms_p90", n, 1e3 * per_frame[per_frame.size() * 9 / 10], "ms");

    // One gated problem, solved alone (and by the dense peer): settled tracks' covariances.
    std::vector<CvState> states;
    Rng rng(7, 8);
    for (const auto& q : s.p) {
      CvState c = cv_initial(q.x, q.y, 1.1, 0.0, ts.measurement_sd, ts.initial_vx_sd, ts.initial_vy_sd);
      for (int k = 0; k < 8; ++k) {
        cv_predict(c, T, ts.process_noise);
        cv_update(c, c.x(), c.y(), ts.measurement_sd * ts.measurement_sd);
      }
      cv_predict(c, T, ts.process_noise);
      states.push_back(c);
    }
    s.detections(det, 0.0003);
    GatedAssociation problem;
    problem.reset(int(det.size()));
    for (auto& c : problem.new_cost) c = ts.new_cost_middle;
    const double r2 = ts.measurement_sd * ts.measurement_sd;
    for (const auto& c : states) {
      const Innovation2 in = cv_innovation(c, r2);
      for (std::size_t j = 0; j < det.size(); ++j) {
        const double d2 = cv_mahalanobis2(c, in, det[j].x, det[j].y);
        if (d2 <= ts.gate) problem.add_pair(int(j), d2);
      }
      problem.end_track(ts.end_cost_middle);
    }
    GatedAssociationSolver solver;
    std::vector<int> a, b;
    const int reps = quick ? 20 : 200;
    solver.solve(problem, a, b);  // warm the buffers
    const auto t0 = Clock::now();
    for (int k = 0; k < reps; ++k) solver.solve(problem, a, b);
    const double solve_s = since(t0) / reps;
    const bool run_peer = n <= (quick ? 400 : 1000);
    if (run_peer) {
      // The same problem, dense: rows = tracks, columns = measurements + one end column per track.
      const int m = int(det.size()), cols = m + n;
      std::vector<double> dense(std::size_t(n) * cols, 1e9);
      for (int i = 0; i < n; ++i) {
        for (int k = problem.pair_start[i]; k < problem.pair_start[i + 1]; ++k)
          dense[std::size_t(i) * cols + problem.pair_measurement[k]] =
              problem.pair_cost[k] - problem.new_cost[problem.pair_measurement[k]];
        dense[std::size_t(i) * cols + m + i] = problem.end_cost[i];
      }
      const auto t1 = Clock::now();
      const double dense_cost = hungarian_dense(dense, n, cols);
      const double dense_s = since(t1);
      double new_total = 0.0;
      for (double c : problem.new_cost) new_total += c;
      const std::string agree =
          ", \"same_optimum\": " +
          std::string(std::abs(dense_cost + new_total - solver.total_cost()) < 1e-6 ? "true" : "false");
      line("solve_ms", n, 1e3 * solve_s, "ms", "dense_hungarian_o3", 1e3 * dense_s, agree);
    } else {
      line("solve_ms", n, 1e3 * solve_s, "ms");
    }
  }
  return 0;
}
