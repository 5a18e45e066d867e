// Scenario keys the sorter reads on top of the parts': feeder.reject_fraction (the target fraction
// of a characteristic curve, as one key), output.steady_window, algorithm.latency.
#include "sortsim/core/config.hpp"
#include "sortsim/sorter/scenario_settings.hpp"

#include <gtest/gtest.h>

using namespace sortsim;

namespace {
sorter::ScenarioSettings read_s1(const std::vector<std::string>& overrides) {
  config::Scenario s = config::Scenario::load("scenarios/s1.yaml");
  for (const auto& o : overrides) s.set(o);
  return sorter::read_scenario_settings(s);
}
double fraction(const sorter::ScenarioSettings& s, const std::string& name) {
  for (std::size_t c = 0; c < s.class_names.size(); ++c)
    if (s.class_names[c] == name) return s.dem.classes[c].feed_fraction;
  return -1.0;
}
}  // namespace

TEST(SorterScenarioSettings, RejectFractionReplacesTheFeedFractions) {
  const auto as_given = read_s1({});
  EXPECT_DOUBLE_EQ(fraction(as_given, "brick"), 0.3);
  EXPECT_DOUBLE_EQ(fraction(as_given, "sand_lime_brick"), 0.7);
  const auto s = read_s1({"feeder.reject_fraction=0.1"});
  EXPECT_DOUBLE_EQ(fraction(s, "brick"), 0.1) << "brick is the class to eject";
  EXPECT_DOUBLE_EQ(fraction(s, "sand_lime_brick"), 0.9);
  try {
    read_s1({"feeder.reject_fraction=1.5"});
    FAIL() << "a fraction above 1 was taken";
  } catch (const config::Error& e) {
    EXPECT_NE(std::string(e.what()).find("feeder.reject_fraction"), std::string::npos) << e.what();
  }
}

TEST(SorterScenarioSettings, SteadyWindowAndLatencyAreCheckedWithTheirKeys) {
  const auto s = read_s1({"output.steady_window=[0.5, 2.5]", "algorithm.latency=0.005"});
  EXPECT_EQ(s.output.steady_window, (std::vector<double>{0.5, 2.5}));
  EXPECT_DOUBLE_EQ(s.algorithm_latency, 0.005);
  EXPECT_FALSE(s.algorithm_plan_blocking);  // the paper's algorithms: commands as made
  EXPECT_TRUE(read_s1({"algorithm.plan_blocking=true"}).algorithm_plan_blocking);
  for (const char* bad : {"output.steady_window=[2.0, 1.0]", "output.steady_window=[1.0]",
                          "algorithm.latency=-0.001", "algorithm.plan_blocking=maybe"}) {
    try {
      read_s1({bad});
      ADD_FAILURE() << bad << " was taken";
    } catch (const config::Error& e) {
      const std::string key = std::string(bad).substr(0, std::string(bad).find('='));
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  }
}
