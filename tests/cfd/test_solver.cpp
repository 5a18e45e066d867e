// The solver's contracts: determinism, exact restart, free-stream preservation, interpolation,
// momentum-source conservation, patches, solids from the machine geometry, output.
#include "sortsim/cfd/flow_solver.hpp"
#include "sortsim/core/io.hpp"
#include "sortsim/core/rng.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

using namespace sortsim;
using namespace sortsim::cfd;

namespace {
// A small nozzle box: open faces, a solid block, a plate, a firing patch. `threaded`: enough cells
// (above the solver's threshold of 8192) for the loops to run on all threads.
Settings box_settings(const std::string& scheme, bool threaded = false) {
  Settings s;
  s.domain_min = Vec3(-0.04, -0.03, -0.04);
  s.domain_max = Vec3(0.06, 0.03, 0.04);
  s.axes[0].cells = threaded ? 25 : 20;
  s.axes[1].cells = threaded ? 18 : 12;
  s.axes[2].cells = threaded ? 20 : 16;
  for (auto& b : s.boundaries) b.type = BoundaryType::Outlet;
  s.boundaries[4].type = BoundaryType::Wall;
  s.convection = scheme;
  InletPatchSpec nozzle;
  nozzle.name = "nozzle";
  nozzle.centre = Vec3(0.015, 0.001, -0.012);
  nozzle.direction = Vec3(0.5, 0, 0.8660254037844386);
  nozzle.diameter = 0.002;
  nozzle.velocity = 40.0;
  s.inlets.push_back(nozzle);
  return s;
}

std::vector<geometry::Part> box_parts() {
  std::vector<geometry::Part> parts(2);
  geometry::Box b;
  b.centre = Vec3(-0.02, 0, -0.02);
  b.half_extent = Vec3(0.02, 0.05, 0.01);
  parts[0].name = "belt";
  parts[0].role = geometry::Role::Belt;
  parts[0].shape = b;
  parts[0].motion.linear = Vec3(1.1, 0, 0);
  geometry::Box p;
  p.centre = Vec3(0.04, 0, -0.02);
  p.axes.col(0) = Vec3::UnitY();
  p.axes.col(1) = Vec3::UnitZ();
  p.axes.col(2) = Vec3::UnitX();
  p.half_extent = Vec3(0.05, 0.015, 0.0);
  parts[1].name = "splitter";
  parts[1].role = geometry::Role::Splitter;
  parts[1].shape = p;
  return parts;
}

std::vector<double> snapshot(const FlowSolver& air) {
  std::vector<double> v;
  for (int c = 0; c < air.grid().cell_count(); ++c) {
    const Vec3 u = air.cell_velocity(c);
    v.insert(v.end(), {u.x(), u.y(), u.z(), air.cell_pressure(c)});
  }
  return v;
}

void run(FlowSolver& air, int steps) {
  for (int k = 0; k < steps; ++k) {
    air.set_patch_velocity(0, (k / 5) % 2 ? 0.0 : 40.0);
    air.step();
  }
}
}  // namespace

TEST(CfdSolver, SameSettingsAndThreadsGiveBitIdenticalResults) {
  for (const std::string scheme : {"tvd_van_leer", "semi_lagrangian_maccormack"}) {
    omp_set_num_threads(2);
    FlowSolver a(box_settings(scheme, true), box_parts()), b(box_settings(scheme, true), box_parts());
    run(a, 6);
    run(b, 6);
    EXPECT_EQ(snapshot(a), snapshot(b)) << scheme;
    EXPECT_EQ(a.time(), b.time());
  }
}

// air.time_step.advection_cfl: a step convects in ceil(Courant / advection_cfl) sub-steps, the open
// jet counted at its exit speed; a limit above every step's Courant number changes no bit; the
// projection still leaves the field divergence-free.
TEST(CfdSolver, ConvectionSubStepsFollowTheCourantNumber) {
  auto stepped = [](double advection_cfl, std::vector<int>* substeps) {
    Settings s = box_settings("semi_lagrangian");
    s.time.cfl = 6.0;
    s.time.advection_cfl = advection_cfl;
    auto air = std::make_unique<FlowSolver>(s, box_parts());
    for (int k = 0; k < 6; ++k) {
      air->step();
      if (substeps) substeps->push_back(air->last_step().advection_substeps);
      EXPECT_LT(air->last_step().divergence, 10.0 * s.pressure.tolerance) << "step " << k;
    }
    return air;
  };
  std::vector<int> none, two, wide;
  const auto plain = stepped(0.0, &none);
  const auto sub = stepped(3.0, &two);
  const auto loose = stepped(100.0, &wide);
  for (int k = 0; k < 6; ++k) {
    EXPECT_EQ(none[k], 1);
    EXPECT_EQ(wide[k], 1);
    // The step's Courant number is 6 along the 40 m/s jet, so two sub-steps of 3 (a third when the
    // field's own rate is a little above the jet's).
    EXPECT_GE(two[k], 2) << "step " << k;
    EXPECT_LE(two[k], 3) << "step " << k;
  }
  EXPECT_EQ(snapshot(*plain), snapshot(*loose));
  EXPECT_NE(snapshot(*plain), snapshot(*sub));
}

// air.time_step.local_substeps: the sub-steps only in the region around fast air. Where the region
// covers the whole box (a coarse box: the jet's reach in a step and the margin of
// ceil(advection_cfl) + 1 cells span it) the local steps give the bits of sub-steps everywhere.
// On a finer box the region is part of it, and the field stays close to that of sub-steps
// everywhere: outside the region the air is slow, one step there is as good as three.
TEST(CfdSolver, LocalConvectionSubStepsKeepTheFieldOfSubStepsEverywhere) {
  auto stepped = [](bool local, int cells_x, double* region, double* divergence) {
    Settings s = box_settings("semi_lagrangian", cells_x > 20);
    if (cells_x <= 20) {
      s.axes[0].cells = cells_x;
      s.axes[1].cells = 6;
      s.axes[2].cells = 8;
    }
    s.time.cfl = 6.0;
    s.time.advection_cfl = 3.0;
    s.time.local_substeps = local;
    auto air = std::make_unique<FlowSolver>(s, box_parts());
    *region = 0.0;
    *divergence = 0.0;
    for (int k = 0; k < 8; ++k) {
      air->set_patch_velocity(0, k < 6 ? 40.0 : 0.0);
      air->step();
      if (k < 6) EXPECT_GE(air->last_step().advection_substeps, 2) << "step " << k;
      *region = std::max(*region, air->last_step().substep_region);
      *divergence = std::max(*divergence, air->last_step().divergence);
    }
    return air;
  };
  double region = 0.0, div = 0.0;
  {
    const auto everywhere = stepped(false, 8, &region, &div);
    EXPECT_EQ(region, 1.0);
    const auto local = stepped(true, 8, &region, &div);
    EXPECT_EQ(region, 1.0);
    EXPECT_EQ(snapshot(*everywhere), snapshot(*local));
  }
  double region_fine = 0.0, div_fine = 0.0;
  const auto everywhere = stepped(false, 25, &region, &div);
  const auto local = stepped(true, 25, &region_fine, &div_fine);
  EXPECT_LT(region_fine, 0.9);
  EXPECT_GT(region_fine, 0.05);
  EXPECT_LT(div_fine, 10.0 * Settings{}.pressure.tolerance);
  const auto a = snapshot(*everywhere), b = snapshot(*local);
  double diff = 0.0, peak = 0.0;
  for (std::size_t q = 0; q < a.size(); q += 4)
    for (int d = 0; d < 3; ++d) {
      diff = std::max(diff, std::fabs(a[q + d] - b[q + d]));
      peak = std::max(peak, std::fabs(a[q + d]));
    }
  std::printf("local sub-steps: region %.3f of the faces, largest cell velocity difference %.3g of %.3g m/s\n",
              region_fine, diff, peak);
  EXPECT_LT(diff, 0.05 * peak);
}

// air.diffusion: legendre. A step of 20 forward-Euler limits (0.8 of it taken) runs in the s stages
// with s (s + 1) / 2 >= 25, i.e. 7; the high-viscosity field decays without the growth forward Euler
// would give at that step (its highest mode amplified ~39 times per step), divergence-free; the
// same settings give the same bits.
TEST(CfdSolver, LegendreDiffusionStagesFollowTheViscousLimit) {
  auto make = [](Diffusion d) {
    Settings s;
    s.domain_min = Vec3(0, 0, 0);
    s.domain_max = Vec3(0.04, 0.04, 0.04);
    s.axes[0].cells = s.axes[1].cells = s.axes[2].cells = 16;
    for (auto& b : s.boundaries) b.type = BoundaryType::Wall;
    s.viscosity = 1.0;  // nu = 0.83 m^2/s: the viscous limit far below the Courant one
    s.diffusion = d;
    s.time.adaptive = false;
    return s;
  };
  // The explicit limit from the solver itself (adaptive, explicit diffusion, a field at rest).
  Settings probe = make(Diffusion::Explicit);
  probe.time.adaptive = true;
  probe.time.viscous_number = 1.0;
  const double dt_fe = FlowSolver(probe).stable_time_step();
  ASSERT_GT(dt_fe, 0.0);
  Settings s = make(Diffusion::Legendre);
  s.time.fixed_dt = 20.0 * dt_fe;
  auto field = [](const Vec3& x) -> Vec3 {
    return Vec3(std::sin(78.5 * x.y()) * std::sin(78.5 * x.z()), 0.0, 0.0) * 0.01;
  };
  FlowSolver a(s), b(s);
  a.set_velocity(field);
  b.set_velocity(field);
  double e = a.kinetic_energy();
  ASSERT_GT(e, 0.0);
  for (int k = 0; k < 5; ++k) {
    a.step();
    b.step();
    EXPECT_EQ(a.last_step().diffusion_iterations, 7) << "step " << k;
    EXPECT_LT(a.kinetic_energy(), e) << "step " << k;
    EXPECT_LT(a.last_step().divergence, 10.0 * s.pressure.tolerance) << "step " << k;
    e = a.kinetic_energy();
  }
  EXPECT_EQ(snapshot(a), snapshot(b));
  // Explicit diffusion refuses the same step, with the limit.
  Settings se = make(Diffusion::Explicit);
  se.time.fixed_dt = s.time.fixed_dt;
  FlowSolver d(se);
  EXPECT_THROW(d.step(), std::exception);
}

// Also with total-pressure open faces, whose boundary pressure follows from the restored velocity.
TEST(CfdSolver, ResumedRunEqualsUninterruptedRun) {
  for (const std::string variant : {"tvd_van_leer", "semi_lagrangian_maccormack", "total_pressure"}) {
    Settings s = box_settings(variant == "total_pressure" ? "semi_lagrangian_maccormack" : variant);
    s.diffusion = variant == "tvd_van_leer" ? Diffusion::Implicit : Diffusion::Explicit;
    s.outlet_total_pressure = variant == "total_pressure";
    FlowSolver straight(s, box_parts());
    run(straight, 8);
    ArchiveWriter w;
    straight.save_state(w);
    run(straight, 8);

    FlowSolver resumed(s, box_parts());
    ArchiveReader r(w.bytes());
    resumed.load_state(r);
    EXPECT_TRUE(r.at_end());
    run(resumed, 8);
    EXPECT_EQ(snapshot(straight), snapshot(resumed)) << variant;
    EXPECT_EQ(straight.time(), resumed.time());
  }
}

// Open faces holding the total pressure: entering air starts from rest, p = -rho u_n^2 / 2 at the
// face it enters by (Bernoulli along the streamline from the still surroundings). A uniform stream
// through a box open at both ends (slip sides: a 1D column of air) then meets an adverse pressure
// difference rho U^2 / 2 over the box length L and slows as rho L dU/dt = -rho U^2 / 2,
// U(t) = U0 / (1 + U0 t / (2 L)); with the static pressure held at 0 nothing resists it.
TEST(CfdSolver, TotalPressureOpenFacesDampAThroughFlow) {
  auto mean_u = [](bool total) {
    Settings s;
    s.domain_min = Vec3(0, 0, 0);
    s.domain_max = Vec3(0.1, 0.05, 0.05);
    s.axes = {AxisSpec{20}, AxisSpec{10}, AxisSpec{10}};
    for (auto& b : s.boundaries) b.type = BoundaryType::Slip;
    s.boundaries[0].type = s.boundaries[1].type = BoundaryType::Outlet;
    s.initial_velocity = Vec3(2, 0, 0);
    s.convection = "semi_lagrangian";
    s.time.cfl = 1.0;
    s.outlet_total_pressure = total;
    FlowSolver air(s);
    air.advance(0.2);
    double sum = 0.0;
    for (int c = 0; c < air.grid().cell_count(); ++c) sum += air.cell_velocity(c).x();
    // The pressure next to the inflow face (first cell, h/2 inside): -rho u^2 / 2 of the air
    // entering there, less the rise over h/2 of the box length.
    const double u_in = air.face_velocity(0, 0, 5, 5);
    const double p_face = air.cell_pressure(air.grid().cell_index(0, 5, 5));
    return std::array<double, 3>{sum / air.grid().cell_count(), u_in, p_face};
  };
  const auto stat = mean_u(false), total = mean_u(true);
  EXPECT_NEAR(stat[0], 2.0, 1e-6);
  const double expected = 2.0 / (1.0 + 2.0 * 0.2 / (2 * 0.1));  // 0.667 m/s
  EXPECT_NEAR(total[0], expected, 0.1 * expected);
  EXPECT_NEAR(total[2], -0.5 * 1.204 * total[1] * total[1], 0.1 * 0.5 * 1.204 * total[1] * total[1]);
}

TEST(CfdSolver, CheckpointOfAnotherGridIsRefused) {
  FlowSolver a(box_settings("tvd_van_leer"));
  ArchiveWriter w;
  a.save_state(w);
  Settings s = box_settings("tvd_van_leer");
  s.axes[0].cells = 26;
  FlowSolver b(s);
  ArchiveReader r(w.bytes());
  EXPECT_THROW(b.load_state(r), std::runtime_error);
}

TEST(CfdSolver, UniformStreamStaysUniform) {
  for (const std::string scheme : {"tvd_van_leer", "semi_lagrangian_maccormack", "upwind"}) {
    Settings s;
    s.domain_min = Vec3(0, 0, 0);
    s.domain_max = Vec3(0.1, 0.05, 0.05);
    s.axes = {AxisSpec{20}, AxisSpec{10}, AxisSpec{10}};
    s.axes[1].stretching = Stretching::Tanh;
    s.axes[1].strength = 1.0;
    s.boundaries[0] = {BoundaryType::Inlet, Vec3(3, 0.5, 0)};
    s.boundaries[1].type = BoundaryType::Outlet;
    for (int f = 2; f < 6; ++f) s.boundaries[f] = {BoundaryType::Inlet, Vec3(3, 0.5, 0)};
    s.boundaries[3].type = BoundaryType::Outlet;
    s.initial_velocity = Vec3(3, 0.5, 0);
    s.convection = scheme;
    FlowSolver air(s);
    for (int k = 0; k < 20; ++k) air.step();
    for (int c = 0; c < air.grid().cell_count(); c += 7) {
      const Vec3 u = air.cell_velocity(c);
      EXPECT_NEAR(u.x(), 3.0, 1e-9) << scheme;
      EXPECT_NEAR(u.y(), 0.5, 1e-9) << scheme;
      EXPECT_NEAR(u.z(), 0.0, 1e-9) << scheme;
    }
  }
}

TEST(CfdSolver, InterpolationIsExactForLinearFields) {
  Settings s;
  s.domain_min = Vec3(0, 0, 0);
  s.domain_max = Vec3(1, 2, 1);
  s.axes = {AxisSpec{8}, AxisSpec{12}, AxisSpec{6}};
  s.axes[0].stretching = Stretching::Focus;
  s.axes[0].strength = 2.0;
  s.axes[0].focus = 0.4;
  for (auto& b : s.boundaries) b.type = BoundaryType::Outlet;
  FlowSolver air(s);
  // A divergence-free linear field survives the projection unchanged.
  const auto field = [](const Vec3& x) { return Vec3(1 + 2 * x.x() + x.y(), 3 - 2 * x.y() + x.z(), x.x() - 0.5); };
  air.set_velocity(field);
  Rng rng(5, 0);
  for (int k = 0; k < 50; ++k) {
    const Vec3 p(rng.uniform(0.15, 0.85), rng.uniform(0.2, 1.8), rng.uniform(0.2, 0.8));
    EXPECT_LT((air.velocity_at(p) - field(p)).norm(), 1e-9) << p.transpose();
  }
  EXPECT_EQ(air.grid().cell_of(Vec3(0.999, 1.999, 0.999)), air.grid().cell_count() - 1);
  EXPECT_EQ(air.grid().cell_of(Vec3(1.5, 0, 0)), -1);
  double total = 0.0;
  for (int c = 0; c < air.grid().cell_count(); ++c) total += air.grid().cell_volume(c);
  EXPECT_NEAR(total, 2.0, 1e-12);
}

TEST(CfdSolver, MomentumSourceIsConservedAndPressureGradientFollowsIt) {
  // A closed box at rest with a uniform body force: the pressure gradient balances it exactly and the
  // air stays at rest (hydrostatics of the dynamic pressure).
  Settings s;
  s.domain_min = Vec3(0, 0, 0);
  s.domain_max = Vec3(0.1, 0.1, 0.1);
  s.axes = {AxisSpec{10}, AxisSpec{10}, AxisSpec{10}};
  FlowSolver air(s);
  for (auto& f : air.momentum_source()) f = Vec3(0, 0, -12.0);  // N/m^3
  for (int k = 0; k < 3; ++k) air.step(1e-3);
  const Vec3 g = air.pressure_gradient_at(Vec3(0.05, 0.05, 0.05));
  // To the solver's tolerance, not to round-off: the second solve starts from the extrapolation of
  // the first two pressures (0 and the balancing one), twice the answer. Measured 1.6e-7 N/m^3.
  EXPECT_NEAR(g.z(), -12.0, 1e-6);
  EXPECT_NEAR(g.x(), 0.0, 1e-6);
  EXPECT_LT(air.last_step().max_velocity, 1e-9);
}

TEST(CfdSolver, TheSourceFieldsForceReachesTheAirExactly) {
  // Open box with walls at z_min and a belt block: every cell keeps a face to put its force on.
  FlowSolver air(box_settings("tvd_van_leer"), box_parts());
  Rng rng(11, 0);
  Vec3 total = Vec3::Zero();
  for (int c = 0; c < air.grid().cell_count(); ++c) {
    if (!air.is_fluid(c)) continue;
    air.momentum_source()[c] = Vec3(rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-5, 5));
    total += air.momentum_source()[c] * air.grid().cell_volume(c);
  }
  const Vec3 applied = air.applied_source_force();
  EXPECT_LT((applied - total).norm(), 1e-12 * total.norm() + 1e-15);
}

TEST(CfdSolver, VolumePatchDeliversItsFlowAndMomentum) {
  Settings s = box_settings("semi_lagrangian_maccormack");
  s.inlets[0].velocity = 30.0;
  FlowSolver air(s);
  const auto& info = air.patch(0);
  EXPECT_EQ(info.kind, PatchKind::Volume);
  EXPECT_NEAR(info.discrete_area, info.area, 1e-12 * info.area);
  // The jet pushes air towards +x, +z: after a few steps the mean velocity near the nozzle points there.
  for (int k = 0; k < 20; ++k) air.step(1e-4);
  const Vec3 u = air.velocity_at(s.inlets[0].centre + 0.004 * s.inlets[0].direction.normalized());
  EXPECT_GT(u.z(), 1.0);
  EXPECT_GT(u.x(), 0.3);
  EXPECT_LT(air.last_step().divergence, 1e-8);
}

namespace {
// An 8 x 4 x 4 cm box of open faces with a wall at x = 0, where a jet patch can sit.
Settings patch_box_settings() {
  Settings s;
  s.domain_min = Vec3(0, -0.02, -0.02);
  s.domain_max = Vec3(0.08, 0.02, 0.02);
  s.axes = {AxisSpec{16}, AxisSpec{16}, AxisSpec{16}};
  for (auto& b : s.boundaries) b.type = BoundaryType::Outlet;
  s.boundaries[0].type = BoundaryType::Wall;
  return s;
}

// A 12 mm jet through that wall along +x.
InletPatchSpec wall_jet() {
  InletPatchSpec p;
  p.name = "jet";
  p.centre = Vec3(0, 0, 0);
  p.direction = Vec3::UnitX();
  p.diameter = 0.012;
  return p;
}
}  // namespace

TEST(CfdSolver, BoundaryPatchSetsItsFacesAndSwitches) {
  Settings s = patch_box_settings();
  FlowSolver air(s);
  const int id = air.add_inlet_patch(wall_jet());
  EXPECT_EQ(air.patch(id).kind, PatchKind::Boundary);
  EXPECT_GT(air.patch(id).discrete_area, 0.0);
  air.set_patch_velocity(id, 5.0);
  air.step(2e-4);
  EXPECT_DOUBLE_EQ(air.face_velocity(0, 0, 8, 8), 5.0);
  air.set_patch_velocity(id, 0.0);
  air.step(2e-4);
  EXPECT_DOUBLE_EQ(air.face_velocity(0, 0, 8, 8), 0.0);
  EXPECT_EQ(air.patch_index("jet"), id);
  EXPECT_EQ(air.patch_index("none"), -1);
}

// The time-step limits follow a valve switch before the next step: the patch's velocity counts at
// once (the cells' part of the rate is cached between steps, the patches' part is not).
TEST(CfdSolver, TimeStepFollowsAPatchSwitchedBetweenSteps) {
  Settings s = patch_box_settings();
  s.convection = "tvd_van_leer";  // a finite Courant limit
  FlowSolver air(s);
  const int id = air.add_inlet_patch(wall_jet());
  air.set_patch_velocity(id, 0.0);
  air.step(1e-4);
  const double calm = air.stable_time_step();
  air.set_patch_velocity(id, 50.0);
  const double blowing = air.stable_time_step();
  EXPECT_LT(blowing, calm);
  air.set_patch_velocity(id, 100.0);
  EXPECT_LT(air.stable_time_step(), blowing);
  air.set_patch_velocity(id, 0.0);
  EXPECT_DOUBLE_EQ(air.stable_time_step(), calm);
}

TEST(CfdSolver, SolidsFromTheMachineGeometry) {
  FlowSolver air(box_settings("tvd_van_leer"), box_parts());
  const auto& g = air.grid();
  EXPECT_FALSE(air.is_fluid(g.cell_of(Vec3(-0.02, 0.0, -0.02))));  // inside the belt block
  EXPECT_TRUE(air.is_fluid(g.cell_of(Vec3(0.02, 0.0, 0.02))));
  // The moving belt drags the air above it along +x.
  air.set_patch_velocity(0, 0.0);
  for (int k = 0; k < 30; ++k) air.step(2e-4);
  EXPECT_GT(air.velocity_at(Vec3(-0.03, 0.0, -0.008)).x(), 0.05);
  // The splitter plate blocks the flow through it: no x-velocity on the faces it cuts.
  const int i = static_cast<int>(std::lround((0.04 - g.lo().x()) / g.width(0, 0)));
  EXPECT_NEAR(g.node(0, i), 0.04, 1e-12);
  EXPECT_EQ(air.face_velocity(0, i, 6, 4), 0.0);
}

TEST(CfdSolver, WritesVtkSeriesAndLog) {
  const std::string dir = (std::filesystem::temp_directory_path() / "sortsim_cfd_test_output").string();
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  Settings s = box_settings("tvd_van_leer");
  s.output.interval = 4e-4;
  s.time.adaptive = false;
  s.time.fixed_dt = 1e-4;
  FlowSolver air(s, box_parts());
  air.set_output_folder(dir);
  for (int k = 0; k < 8; ++k) air.step();
  EXPECT_TRUE(std::filesystem::exists(dir + "/air.pvd"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/air_000000.vtr"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/air_000002.vtr"));
  const std::string pvd = io::read_file(dir + "/air.pvd");
  EXPECT_NE(pvd.find("air_000002.vtr"), std::string::npos);
  const std::string vtr = io::read_file(dir + "/air_000002.vtr");
  EXPECT_NE(vtr.find("vorticity_magnitude"), std::string::npos);
  EXPECT_NE(vtr.find("void_fraction"), std::string::npos);
  const std::string log = io::read_file(dir + "/air_log.csv");
  EXPECT_NE(log.find("pressure_iterations"), std::string::npos);
  EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 9);
  std::filesystem::remove_all(dir);
}

TEST(CfdSolver, BadPatchesAreRefused) {
  Settings s = box_settings("tvd_van_leer");
  s.inlets[0].centre = Vec3(-0.02, 0.0, -0.02);  // inside the belt block
  EXPECT_THROW(FlowSolver(s, box_parts()), std::invalid_argument);
  Settings closed = box_settings("tvd_van_leer");
  for (auto& b : closed.boundaries) b.type = BoundaryType::Wall;
  EXPECT_THROW(FlowSolver(closed, box_parts()), std::invalid_argument);  // no outlet for its air
  FlowSolver air(box_settings("tvd_van_leer"));
  EXPECT_THROW(air.set_void_fraction(std::vector<double>(3, 1.0)), std::invalid_argument);
  EXPECT_THROW(air.set_void_fraction(std::vector<double>(air.grid().cell_count(), 0.0)), std::invalid_argument);
}

// An inlet face takes its air from outside the domain, where there are no particles: the volume
// flux through it is U A whatever the void fraction of the cell inside (a bed on its distributor).
// With the cell's eps on the face instead, only eps U A entered (the fluidised bed then saw half its
// superficial velocity when it rested on the inflow face).
TEST(CfdSolver, InletCarriesItsVolumeFluxIntoAPackedLayer) {
  Settings s;
  s.domain_min = Vec3(0, 0, 0);
  s.domain_max = Vec3(0.02, 0.02, 0.04);
  s.axes = {AxisSpec{5}, AxisSpec{5}, AxisSpec{10}};
  for (auto& b : s.boundaries) b.type = BoundaryType::Slip;
  s.boundaries[4] = {BoundaryType::Inlet, Vec3(0, 0, 0.8)};
  s.boundaries[5].type = BoundaryType::Outlet;
  s.initial_velocity = Vec3(0, 0, 0.8);
  FlowSolver air(s);
  std::vector<double> eps(air.grid().cell_count(), 1.0);
  for (int j = 0; j < 5; ++j)
    for (int i = 0; i < 5; ++i) eps[air.grid().cell_index(i, j, 0)] = 0.45;  // a packed layer on the inlet
  air.set_void_fraction(eps);
  for (int k = 0; k < 30; ++k) air.step();
  for (int j = 0; j < 5; ++j)
    for (int i = 0; i < 5; ++i) {
      EXPECT_NEAR(air.face_velocity(2, i, j, 10), 0.8, 1e-6);  // outlet: all of U A leaves
      EXPECT_NEAR(air.face_velocity(2, i, j, 1), 0.8 / (0.5 * (0.45 + 1.0)), 1e-6)
          << "the face above the layer carries eps_f u_f = U";
    }
}
