// Progress lines with ETA on stderr, wall-clock timers per part, and a quiet switch (-q).
#pragma once

#include <chrono>
#include <map>
#include <string>

namespace sortsim {

// Global verbosity: false after -q. Errors are always printed.
bool verbose();
void set_verbose(bool on);
// Informational message to stderr unless quiet.
void info(const std::string& message);
void warn(const std::string& message);  // always printed, prefixed "warning: "

class Progress {
 public:
  // `total` in the unit of `done` (e.g. simulated seconds). Prints at most every `interval_s`.
  // `start` is where this process began (a resumed run's checkpoint time): the ETA is the rate
  // of the work done since then applied to what is left.
  Progress(std::string label, double total, double interval_s = 1.0, double start = 0.0);
  void update(double done, const std::string& extra = "");
  void finish(const std::string& extra = "");

 private:
  std::string label_;
  double total_;
  double interval_s_;
  double start_done_;
  std::chrono::steady_clock::time_point start_, last_;
  bool tty_;
  bool printed_ = false;
};

// Accumulated wall seconds per named part ("dem", "cfd", "render" ...).
class WallTimers {
 public:
  void add(const std::string& name, double seconds) { seconds_[name] += seconds; }
  double get(const std::string& name) const {
    auto it = seconds_.find(name);
    return it == seconds_.end() ? 0.0 : it->second;
  }
  const std::map<std::string, double>& all() const { return seconds_; }

 private:
  std::map<std::string, double> seconds_;
};

class ScopedTimer {
 public:
  ScopedTimer(WallTimers& t, const char* name)
      : t_(t), name_(name), start_(std::chrono::steady_clock::now()) {}
  ~ScopedTimer() {
    t_.add(name_, std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count());
  }

 private:
  WallTimers& t_;
  const char* name_;
  std::chrono::steady_clock::time_point start_;
};

double wall_seconds_since(std::chrono::steady_clock::time_point t0);

}  // namespace sortsim
