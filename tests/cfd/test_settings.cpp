// The `air:` reader: defaults, documentation mode, and clear errors for bad input.
#include "sortsim/cfd/flow_solver.hpp"
#include "sortsim/cfd/settings.hpp"

#include <gtest/gtest.h>

#include <string>

using namespace sortsim;
using namespace sortsim::cfd;

namespace {
std::string error_of(const std::string& yaml) {
  try {
    auto s = config::Scenario::from_string(yaml, "air.yaml");
    read_settings(s.root());
  } catch (const config::Error& e) {
    return e.what();
  }
  return "";
}
const char* kBox = "air:\n  domain: {min: [0, 0, 0], max: [0.1, 0.2, 0.12]}\n";
}  // namespace

TEST(CfdSettings, DefaultsAreAirInTheNozzleBox) {
  auto s = config::Scenario::from_string(kBox, "air.yaml");
  const Settings st = read_settings(s.root());
  EXPECT_DOUBLE_EQ(st.density, 1.204);
  EXPECT_DOUBLE_EQ(st.viscosity, 1.81e-5);
  EXPECT_EQ(st.axes[0].cells, 25);  // 0.1 m / 4 mm
  EXPECT_EQ(st.axes[1].cells, 50);
  EXPECT_EQ(st.axes[2].cells, 30);
  EXPECT_EQ(st.convection, "tvd_van_leer");
  EXPECT_TRUE(st.time.adaptive);
  for (const auto& b : st.boundaries) EXPECT_EQ(b.type, BoundaryType::Outlet);
  s.check_unknown_keys();
  // Defaults are written back into the resolved scenario.
  EXPECT_NE(s.to_yaml().find("convection"), std::string::npos);
}

TEST(CfdSettings, ReadsEveryKind) {
  const std::string yaml = std::string(kBox) +
                           "  grid:\n    cells: [8, 16, 4]\n    stretching: {z: {type: tanh, strength: 1.2}}\n"
                           "  convection: semi_lagrangian_maccormack\n"
                           "  time_step: {control: fixed, fixed: 2.0e-4}\n"
                           "  boundaries:\n    y_max: {type: wall, velocity: [1.1, 0, 0]}\n"
                           "    x_min: {type: inlet, velocity: [3, 0, 0]}\n"
                           "  inlets:\n    - {name: n1, centre: [0.05, 0.1, 0.01], direction: [0, 0, 1], "
                           "diameter: 0.002, velocity: 20}\n"
                           "  output: {interval: 0.01}\n";
  auto s = config::Scenario::from_string(yaml, "air.yaml");
  const Settings st = read_settings(s.root());
  s.check_unknown_keys();
  EXPECT_EQ(st.axes[1].cells, 16);
  EXPECT_EQ(st.axes[2].stretching, Stretching::Tanh);
  EXPECT_FALSE(st.time.adaptive);
  EXPECT_DOUBLE_EQ(st.time.fixed_dt, 2e-4);
  EXPECT_EQ(st.boundaries[3].type, BoundaryType::Wall);
  EXPECT_DOUBLE_EQ(st.boundaries[3].velocity.x(), 1.1);
  ASSERT_EQ(st.inlets.size(), 1u);
  EXPECT_EQ(st.inlets[0].name, "n1");
  EXPECT_EQ(st.time.fixed_dt_key, "air.time_step.fixed");
  EXPECT_EQ(st.time.fixed_dt_location.line, 7);
}

TEST(CfdSettings, ReadsTheDiffusionSchemes) {
  for (const auto& [word, scheme] : {std::pair<const char*, Diffusion>{"explicit", Diffusion::Explicit},
                                     {"implicit", Diffusion::Implicit},
                                     {"legendre", Diffusion::Legendre}}) {
    auto s = config::Scenario::from_string(std::string(kBox) + "  diffusion: " + word + "\n", "air.yaml");
    EXPECT_EQ(read_settings(s.root()).diffusion, scheme) << word;
  }
  auto s = config::Scenario::from_string(std::string(kBox) + "  diffusion: rkl\n", "air.yaml");
  try {
    read_settings(s.root());
    FAIL() << "diffusion: rkl was accepted";
  } catch (const config::Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("air.diffusion"), std::string::npos) << m;
    EXPECT_NE(m.find("legendre"), std::string::npos) << m;
  }
}

TEST(CfdSettings, ReadsLocalSubSteps) {
  auto s = config::Scenario::from_string(
      std::string(kBox) + "  time_step: {advection_cfl: 3.5, local_substeps: true}\n", "air.yaml");
  EXPECT_TRUE(read_settings(s.root()).time.local_substeps);
  EXPECT_FALSE(read_settings(config::Scenario::from_string(kBox, "air.yaml").root()).time.local_substeps);
  auto b = config::Scenario::from_string(std::string(kBox) + "  time_step: {local_substeps: sometimes}\n",
                                         "air.yaml");
  try {
    read_settings(b.root());
    FAIL() << "local_substeps: sometimes was accepted";
  } catch (const config::Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("air.time_step.local_substeps"), std::string::npos) << m;
    EXPECT_NE(m.find("air.yaml"), std::string::npos) << m;
  }  auto periodic = config::Scenario::from_string(
      std::string(kBox) + "  time_step: {local_substeps: true}\n"
                          "  boundaries: {y_min: {type: periodic}, y_max: {type: periodic}}\n", "air.yaml");
  try {
    read_settings(periodic.root());
    FAIL() << "local_substeps with a periodic axis was accepted";
  } catch (const config::Error& e) {
    EXPECT_NE(std::string(e.what()).find("air.time_step.local_substeps"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("y periodic"), std::string::npos) << e.what();
  }
}

TEST(CfdSettings, DocumentingModeDoesNotThrow) {
  config::Documenter d;
  EXPECT_NO_THROW(read_settings(d.root()));
  const std::string md = d.markdown();
  EXPECT_NE(md.find("`air.pressure.tolerance`"), std::string::npos);
  EXPECT_NE(md.find("`air.boundaries.z_max.type`"), std::string::npos);
  EXPECT_NE(md.find("`air.inlets[].diameter`"), std::string::npos);
}

TEST(CfdSettings, BadInputNamesFileKeyAndLimit) {
  std::string e = error_of("air:\n  density: 1.2\n");
  EXPECT_NE(e.find("air.domain"), std::string::npos) << e;

  e = error_of(std::string(kBox) + "  convection: quick\n");
  EXPECT_NE(e.find("air.yaml:3"), std::string::npos) << e;
  EXPECT_NE(e.find("tvd_van_leer"), std::string::npos) << e;  // lists the valid schemes

  e = error_of(std::string(kBox) + "  boundaries:\n    z_min: {type: wall, velocity: [0, 0, 1]}\n");
  EXPECT_NE(e.find("air.boundaries.z_min.velocity"), std::string::npos) << e;
  EXPECT_NE(e.find("tangential"), std::string::npos) << e;

  e = error_of(std::string(kBox) + "  boundaries:\n    x_min: {type: periodic}\n");
  EXPECT_NE(e.find("x_max"), std::string::npos) << e;

  e = error_of(std::string(kBox) + "  time_step: {cfl: 1.5}\n");
  EXPECT_NE(e.find("air.time_step.cfl"), std::string::npos) << e;
  EXPECT_NE(e.find("stability limit"), std::string::npos) << e;

  e = error_of(std::string(kBox) + "  time_step: {advection_cfl: -1}\n");
  EXPECT_NE(e.find("air.yaml:3"), std::string::npos) << e;
  EXPECT_NE(e.find("air.time_step.advection_cfl"), std::string::npos) << e;
  EXPECT_NE(e.find(">= 0"), std::string::npos) << e;

  e = error_of(std::string(kBox) + "  grid: {cells: [10, 2.5, 3]}\n");
  EXPECT_NE(e.find("air.grid.cells"), std::string::npos) << e;

  e = error_of("air:\n  domain: {min: [0, 0, 0], max: [0.1, -0.2, 0.12]}\n");
  EXPECT_NE(e.find("air.domain.max"), std::string::npos) << e;

  e = error_of(std::string(kBox) + "  inlets:\n    - {name: a, centre: [0, 0, 0], diameter: -1}\n");
  EXPECT_NE(e.find("air.inlets[0].diameter"), std::string::npos) << e;
}

TEST(CfdSettings, FixedStepAboveTheLimitIsRefusedWithTheLimit) {
  const std::string yaml = std::string(kBox) +
                           "  grid: {cells: [10, 20, 12]}\n"
                           "  initial_velocity: [20, 0, 0]\n"
                           "  time_step:\n    control: fixed\n    fixed: 1.0e-3\n";
  auto s = config::Scenario::from_string(yaml, "air.yaml");
  FlowSolver air(read_settings(s.root()));
  try {
    air.step();
    FAIL() << "a time step of Courant number 2 was accepted";
  } catch (const config::Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("air.yaml:7"), std::string::npos) << m;
    EXPECT_NE(m.find("air.time_step.fixed"), std::string::npos) << m;
    // h / u = 10 mm / 20 m/s, a little less for the (explicit) viscous term
    EXPECT_NE(m.find("stability limit 0.0004997"), std::string::npos) << m;
    EXPECT_NE(m.find("found 0.001 s"), std::string::npos) << m;
  }
  EXPECT_EQ(air.steps(), 0);  // nothing was changed
}
