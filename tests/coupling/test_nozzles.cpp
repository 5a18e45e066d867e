#include "sortsim/core/config.hpp"
#include "sortsim/coupling/coupled_simulation.hpp"
#include "sortsim/coupling/nozzle_array.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

using namespace sortsim::coupling;

namespace {
ValveSettings paper_valves() {
  ValveSettings s;  // defaults: 1 ms delays, 0.4/0.6 ms time constants, 3.5 ms blocking, block
  return s;
}
ValveSettings strict_valves() {
  ValveSettings s;
  s.command_rule = ValveSettings::CommandRule::drop;
  return s;
}
ValveSettings merging_valves(double gap = 0.0) {
  ValveSettings s;
  s.command_rule = ValveSettings::CommandRule::merge;
  s.merge_gap = gap;
  return s;
}
}  // namespace

TEST(CouplingNozzleController, StrictRuleDropsOverlappingCommandsAndCountsThemBlocked) {
  NozzleController c(2, strict_valves());
  EXPECT_EQ(c.command({1, 0.010, 0.004}, 0.0), CommandStatus::scheduled);  // [10, 14) ms
  // Overlaps the accepted activation: under the paper's rule the nozzle cannot be activated.
  EXPECT_EQ(c.command({1, 0.012, 0.004}, 0.0), CommandStatus::blocked);
  EXPECT_EQ(c.command({1, 0.009, 0.010}, 0.0), CommandStatus::blocked);  // covers it whole
  auto a = c.activations(1, 0.0);
  ASSERT_EQ(a.size(), 1u);
  EXPECT_DOUBLE_EQ(a[0].start, 0.010);
  EXPECT_DOUBLE_EQ(a[0].end, 0.014);
  EXPECT_EQ(c.counts().blocked, 2);
  EXPECT_EQ(c.counts().merged, 0);
  EXPECT_EQ(c.counts().issued, 3);
}

TEST(CouplingNozzleController, MergesOverlappingCommands) {
  NozzleController c(4, paper_valves());  // the paper's rule: an open valve stays open
  EXPECT_EQ(c.command({1, 0.010, 0.004}, 0.0), CommandStatus::scheduled);
  EXPECT_EQ(c.command({1, 0.012, 0.004}, 0.0), CommandStatus::merged);
  auto a = c.activations(1, 0.0);
  ASSERT_EQ(a.size(), 1u);
  EXPECT_DOUBLE_EQ(a[0].start, 0.010);
  EXPECT_DOUBLE_EQ(a[0].end, 0.016);
  EXPECT_EQ(c.counts().merged, 1);
}

TEST(CouplingNozzleController, BlocksWithinBlockingTimeBeforeAndAfter) {
  NozzleController c(4, paper_valves());
  ASSERT_EQ(c.command({0, 0.010, 0.002}, 0.0), CommandStatus::scheduled);  // [10, 12) ms
  // Starts 3.4 ms after the end: inside the 3.5 ms blocking window -> dropped and counted.
  EXPECT_EQ(c.command({0, 0.0154, 0.002}, 0.0), CommandStatus::blocked);
  // Ends 3.0 ms before the start: blocked too.
  EXPECT_EQ(c.command({0, 0.005, 0.002}, 0.0), CommandStatus::blocked);
  // 3.6 ms after the end: fine.
  EXPECT_EQ(c.command({0, 0.0156, 0.002}, 0.0), CommandStatus::scheduled);
  // Another nozzle is independent.
  EXPECT_EQ(c.command({1, 0.0154, 0.002}, 0.0), CommandStatus::scheduled);
  EXPECT_EQ(c.counts().blocked, 2);
  EXPECT_EQ(c.counts().issued, 5);
  EXPECT_EQ(c.activations(0, 0.0).size(), 2u);
}

TEST(CouplingNozzleController, MergeGapJoinsCloseCommandsInsteadOfBlocking) {
  ValveSettings v = merging_valves(paper_valves().blocking_time);
  NozzleController c(1, v);
  ASSERT_EQ(c.command({0, 0.010, 0.002}, 0.0), CommandStatus::scheduled);  // [10, 12) ms
  // 3.4 ms after the end: blocked under the paper's rule, joined here (valve open 10..17.4 ms).
  EXPECT_EQ(c.command({0, 0.0154, 0.002}, 0.0), CommandStatus::merged);
  // 3.6 ms after the new end: neither joined nor blocked.
  EXPECT_EQ(c.command({0, 0.0210, 0.002}, 0.0), CommandStatus::scheduled);
  const auto a = c.activations(0, 0.0);
  ASSERT_EQ(a.size(), 2u);
  EXPECT_DOUBLE_EQ(a[0].start, 0.010);
  EXPECT_DOUBLE_EQ(a[0].end, 0.0174);
  EXPECT_GE(a[1].start - a[0].end, v.blocking_time - 1e-12);
  EXPECT_EQ(c.counts().blocked, 0);
}

TEST(CouplingNozzleController, MergeThatWouldViolateBlockingIsBlocked) {
  NozzleController c(1, merging_valves());
  ASSERT_EQ(c.command({0, 0.010, 0.002}, 0.0), CommandStatus::scheduled);  // [10, 12)
  ASSERT_EQ(c.command({0, 0.016, 0.002}, 0.0), CommandStatus::scheduled);  // [16, 18): gap 4 ms
  // Overlaps the first and would extend it to 14 ms: 2 ms before the second -> blocked.
  EXPECT_EQ(c.command({0, 0.011, 0.003}, 0.0), CommandStatus::blocked);
  EXPECT_EQ(c.activations(0, 0.0)[0].end, 0.012);
}

TEST(CouplingNozzleController, LateAndInvalidCommandsAreCounted) {
  NozzleController c(2, paper_valves());
  EXPECT_EQ(c.command({0, 0.001, 0.002}, 0.005), CommandStatus::late);
  EXPECT_EQ(c.command({5, 0.010, 0.002}, 0.0), CommandStatus::invalid);
  EXPECT_EQ(c.command({0, 0.010, -1.0}, 0.0), CommandStatus::invalid);
  // Started in the past but not over: starts now.
  EXPECT_EQ(c.command({1, 0.004, 0.003}, 0.005), CommandStatus::scheduled);
  EXPECT_DOUBLE_EQ(c.activations(1, 0.0)[0].start, 0.005);
  EXPECT_EQ(c.counts().late, 1);
  EXPECT_EQ(c.counts().invalid, 2);
}

TEST(CouplingValveArray, CvodeMatchesTheAnalyticFirstOrderResponse) {
  // The valve ODE (dead time + first-order lag) against its closed-form solution.
  NozzleController c(3, paper_valves());
  ASSERT_EQ(c.command({1, 0.002, 0.003}, 0.0), CommandStatus::scheduled);
  ValveArray v(c);
  double max_err = 0.0;
  for (int k = 1; k <= 200; ++k) {
    const double t = k * 5e-5;
    v.advance_to(t);
    const double ref = ValveArray::analytic_opening(c.settings(), 0.002, 0.005, t);
    max_err = std::max(max_err, std::fabs(v.opening(1) - ref));
    EXPECT_EQ(v.opening(0), 0.0);
  }
  EXPECT_LT(max_err, 1e-5);
}

TEST(CouplingValveArray, SwitchTimesARoundingErrorApartAreIntegrated) {
  // Two nozzles switching one ulp apart late in a run (as two windows can, after arithmetic): CVODE
  // refuses so short an interval (CV_TOO_CLOSE, a demo run died of it at t = 2.86 s), so the step
  // across it must not go to CVODE.
  NozzleController c(2, paper_valves());
  const double t0 = 2.0, t1 = std::nextafter(2.0, 3.0);
  ASSERT_EQ(c.command({0, t0, 0.003}, 0.0), CommandStatus::scheduled);
  ASSERT_EQ(c.command({1, t1, 0.003}, 0.0), CommandStatus::scheduled);
  ValveArray v(c);
  for (int k = 0; k <= 200; ++k) {
    const double t = 1.999 + k * 5e-5;
    ASSERT_NO_THROW(v.advance_to(t)) << "t = " << t;
    const double ref = ValveArray::analytic_opening(c.settings(), t0, t0 + 0.003, t);
    EXPECT_NEAR(v.opening(0), ref, 1e-5);
    EXPECT_NEAR(v.opening(1), ref, 1e-5);
  }
}

TEST(CouplingValveArray, SaveAndLoadContinueIdentically) {
  NozzleController c(2, paper_valves());
  c.command({0, 0.001, 0.004}, 0.0);
  ValveArray a(c), b(c);
  a.advance_to(0.003);
  sortsim::ArchiveWriter w;
  a.save_state(w);
  sortsim::ArchiveReader r(w.bytes());
  b.load_state(r);
  a.advance_to(0.006);
  b.advance_to(0.006);
  EXPECT_EQ(a.opening(0), b.opening(0));
}

TEST(CouplingEffectiveJet, ChokedNozzleThrustAndMomentumFlux) {
  // 4 bar absolute supply, 1.5 mm nozzle, Cd = 1: choked (p0/pa > 1.893). Isentropic choked flow:
  // mdot = A p0 sqrt(gamma/(R T0)) (2/(gamma+1))^3 = 1.672e-3 kg/s, u_e = 313.3 m/s,
  // p_e = 0.5283 p0 (Anderson, Modern Compressible Flow, ch. 5).
  const EffectiveJet j = effective_jet(4.0e5, 1.5e-3, 1.0, 16e-6);
  EXPECT_NEAR(j.mass_flow, 1.672e-3, 0.01e-3);
  const double A = M_PI / 4 * 1.5e-3 * 1.5e-3;
  EXPECT_NEAR(j.thrust, j.mass_flow * 313.3 + (0.5283 * 4.0e5 - 101325.0) * A, 2e-3);
  EXPECT_NEAR(1.204 * j.velocity * j.velocity * j.area, j.thrust, 1e-9);
}

// The valve rule is read by name; a wrong name or a merge gap without the merge rule names the key.
TEST(CouplingNozzleController, ValveRuleKeysAreCheckedWhereTheyAreRead) {
  auto read = [](const std::string& yaml) {
    auto sc = sortsim::config::Scenario::from_string(yaml, "valve.yaml");
    return read_valve_settings(sc.root().section("valve", ""));
  };
  EXPECT_EQ(read("valve: {}\n").command_rule, ValveSettings::CommandRule::block);
  EXPECT_EQ(read("valve: {command_rule: drop}\n").command_rule, ValveSettings::CommandRule::drop);
  EXPECT_DOUBLE_EQ(read("valve: {command_rule: merge, merge_gap: 0.002}\n").merge_gap, 0.002);
  for (const char* bad : {"valve: {command_rule: join}\n", "valve: {merge_gap: 0.002}\n",
                          "valve: {command_rule: merge, merge_gap: 0.004}\n"}) {
    try {
      read(bad);
      ADD_FAILURE() << "accepted: " << bad;
    } catch (const sortsim::config::Error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("valve.yaml"), std::string::npos) << what;
      EXPECT_TRUE(what.find("command_rule") != std::string::npos || what.find("merge_gap") != std::string::npos)
          << what;
    }
  }
}

// coupling.idle_interval: the longest interval while the air is idle; a negative one is refused with
// the file, line and key.
TEST(CouplingSettings, IdleIntervalIsReadAndANegativeOneIsRefused) {
  auto ok = sortsim::config::Scenario::from_string("coupling:\n  idle_interval: 0.005\n", "c.yaml");
  EXPECT_DOUBLE_EQ(read_settings(ok.root()).idle_interval, 0.005);
  std::string e;
  try {
    auto bad = sortsim::config::Scenario::from_string("coupling:\n  idle_interval: -0.001\n", "c.yaml");
    read_settings(bad.root());
  } catch (const sortsim::config::Error& err) {
    e = err.what();
  }
  EXPECT_NE(e.find("c.yaml:2"), std::string::npos) << e;
  EXPECT_NE(e.find("coupling.idle_interval"), std::string::npos) << e;
  EXPECT_NE(e.find(">= 0"), std::string::npos) << e;
}
