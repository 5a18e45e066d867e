#include "sortsim/core/progress.hpp"

#include <unistd.h>

#include <cstdio>

namespace sortsim {

namespace {
bool g_verbose = true;
std::string format_duration(double s) {
  char buf[32];
  if (s < 0 || s != s) return "?";
  if (s < 60)
    std::snprintf(buf, sizeof buf, "%.0fs", s);
  else if (s < 3600)
    std::snprintf(buf, sizeof buf, "%dm%02ds", static_cast<int>(s) / 60, static_cast<int>(s) % 60);
  else
    std::snprintf(buf, sizeof buf, "%dh%02dm", static_cast<int>(s) / 3600,
                  (static_cast<int>(s) % 3600) / 60);
  return buf;
}
}  // namespace

bool verbose() { return g_verbose; }
void set_verbose(bool on) { g_verbose = on; }
void info(const std::string& message) {
  if (g_verbose) std::fprintf(stderr, "%s\n", message.c_str());
}
void warn(const std::string& message) { std::fprintf(stderr, "warning: %s\n", message.c_str()); }

double wall_seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

Progress::Progress(std::string label, double total, double interval_s, double start)
    : label_(std::move(label)),
      total_(total),
      interval_s_(interval_s),
      start_done_(start),
      start_(std::chrono::steady_clock::now()),
      last_(start_),
      tty_(isatty(2) != 0) {}

void Progress::update(double done, const std::string& extra) {
  if (!g_verbose) return;
  const auto now = std::chrono::steady_clock::now();
  if (printed_ && std::chrono::duration<double>(now - last_).count() < interval_s_) return;
  last_ = now;
  printed_ = true;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double frac = total_ > 0 ? done / total_ : 0.0;
  const double since = done - start_done_;
  const double eta = since > 0 ? elapsed * (total_ - done) / since : -1.0;
  std::fprintf(stderr, "%s%s %5.1f%% %s elapsed %s ETA %s%s", tty_ ? "\r" : "", label_.c_str(),
               100.0 * frac, extra.c_str(), format_duration(elapsed).c_str(),
               format_duration(eta).c_str(), tty_ ? "\033[K" : "\n");
  std::fflush(stderr);
}

void Progress::finish(const std::string& extra) {
  if (!g_verbose) return;
  const double elapsed = wall_seconds_since(start_);
  std::fprintf(stderr, "%s%s done %s in %s\n", tty_ ? "\r" : "", label_.c_str(), extra.c_str(),
               format_duration(elapsed).c_str());
}

}  // namespace sortsim
