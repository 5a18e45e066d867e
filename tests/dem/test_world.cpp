// The engine as a whole: neighbour lists against brute force, determinism, checkpoints, the
// feeder, hoppers, free rotation of an asymmetric cluster, external loads, output.
#include "dem_test_util.hpp"

#include "sortsim/core/io.hpp"
#include "sortsim/core/rng.hpp"
#include "sortsim/dem/output.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

using namespace sortsim;
using namespace sortsim::dem;

namespace {

geometry::Part box_part(const std::string& name, geometry::Role role, const Vec3& c, const Vec3& h,
                        const std::string& material = "steel") {
  geometry::Box b;
  b.centre = c;
  b.half_extent = h;
  geometry::Part p;
  p.name = name;
  p.role = role;
  p.shape = b;
  p.material = material;
  return p;
}

// A small sorter end: belt (moving box) with its drum and skirts, a hopper below the end, the
// feed region just above the belt near its end (particles fly off within ~0.05 s).
struct MiniMachine {
  std::vector<geometry::Part> parts;
  geometry::Aabb domain;
  geometry::Box feed;
  MiniMachine() {
    auto belt = box_part("belt", geometry::Role::Belt, Vec3(-0.05, 0, -0.02),
                         Vec3(0.05, 0.05, 0.02), "belt");
    belt.motion.linear = Vec3(1.1, 0, 0);
    parts.push_back(belt);
    geometry::Cylinder cy;
    cy.centre = Vec3(0, 0, -0.02);
    cy.axis = Vec3::UnitY();
    cy.radius = 0.02;
    cy.half_length = 0.05;
    geometry::Part drum;
    drum.name = "drum";
    drum.role = geometry::Role::Belt;
    drum.shape = cy;
    drum.motion.angular = Vec3(0, 1.1 / 0.02, 0);
    drum.motion.centre = cy.centre;
    drum.material = "belt";
    parts.push_back(drum);
    for (int side : {-1, 1}) {  // skirts: plates (zero thickness) along the belt edges
      auto skirt = box_part(side < 0 ? "skirt_l" : "skirt_r", geometry::Role::Wall,
                            Vec3(-0.05, side * 0.05, 0.02), Vec3(0.05, 0.02, 0.0));
      auto& b = std::get<geometry::Box>(skirt.shape);
      b.axes.col(1) = Vec3::UnitZ();
      b.axes.col(2) = -Vec3::UnitY();
      parts.push_back(skirt);
    }
    parts.push_back(box_part("accept", geometry::Role::Hopper, Vec3(0.05, 0, -0.08),
                             Vec3(0.1, 0.2, 0.04), ""));
    domain.lo = Vec3(-0.12, -0.12, -0.15);
    domain.hi = Vec3(0.3, 0.12, 0.08);
    feed.centre = Vec3(-0.07, 0, 0.014);
    feed.half_extent = Vec3(0.02, 0.035, 0.008);
  }
};

std::string mini_yaml(int threads) {
  return demtest::two_classes("  threads: " + std::to_string(threads) + "\n",
                              ", velocity: [1.1, 0, -0.2]");
}

std::vector<double> state_of(const World& w) {
  std::vector<double> v;
  for (std::size_t i = 0; i < w.particle_count(); ++i) {
    const auto p = w.particle(i);
    v.push_back(static_cast<double>(p.id));
    for (int k = 0; k < 3; ++k) v.push_back(p.position[k]), v.push_back(p.velocity[k]),
        v.push_back(p.angular_velocity[k]);
    for (int k = 0; k < 4; ++k) v.push_back(p.orientation.coeffs()[k]);
  }
  return v;
}

bool bit_equal(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

}  // namespace

TEST(DemWorld, ContactsMatchBruteForce) {
  const auto s = demtest::settings(
      "dem:\n  gravity: [0, 0, 0]\n  threads: 2\n  skin: 0.001\n"
      "feeder: {mass_flow: 0}\n"
      "particle_classes:\n  g:\n    feed_fraction: 1\n    shape: {templates: 3, min_diameter: 0.004}\n");
  World w(s, {}, geometry::Aabb{Vec3::Constant(-0.05), Vec3::Constant(0.05)}, std::nullopt, 3);
  Rng rng(5, 5);
  for (int i = 0; i < 250; ++i)
    w.add_particle(0, w.class_shapes(0)[rng.below(3)], rng.uniform(0.004, 0.008),
                   Vec3(rng.uniform(-0.03, 0.03), rng.uniform(-0.03, 0.03), rng.uniform(-0.03, 0.03)),
                   Eigen::Quaterniond::UnitRandom(), Vec3(rng.normal(), rng.normal(), rng.normal()) * 0.2);
  for (int step = 0; step < 300; ++step) {
    w.step();
    if (step % 100) continue;
    long brute = 0;
    for (std::size_t a = 0; a < w.sphere_count(); ++a)
      for (std::size_t b = a + 1; b < w.sphere_count(); ++b) {
        const auto sa = w.sphere(a), sb = w.sphere(b);
        if (sa.particle != sb.particle &&
            (sa.centre - sb.centre).norm() < sa.radius + sb.radius)
          ++brute;
      }
    // Contacts are counted during the force loop, i.e. at the positions of this step.
    EXPECT_EQ(w.cost().contacts, brute) << "step " << step;
  }
  EXPECT_GT(w.cost().rebuilds, 1);
}

// A bed carried on a belt and falling off its end, without a feeder (an insertion rebuilds the
// lists anyway): the lists must find every contact between rebuilds (checked at every third step).
TEST(DemWorld, ContactsMatchBruteForceOnAMovingBelt) {
  MiniMachine m;
  const auto s = demtest::settings(demtest::two_classes("  threads: 2\n", "", 0.0));
  World w(s, m.parts, m.domain, std::nullopt, 13);
  Rng rng(3, 3);
  for (int i = 0; i < 9; ++i)
    for (int j = 0; j < 8; ++j)
      for (int k = 0; k < 2; ++k) {
        const int cls = (i + j + k) % 2;
        w.add_particle(cls, w.class_shapes(cls)[rng.below(w.class_shapes(cls).size())], 0.005,
                       Vec3(-0.085 + 0.01 * i, -0.035 + 0.01 * j, 0.006 + 0.01 * k),
                       Eigen::Quaterniond::UnitRandom(),
                       Vec3(rng.normal(), rng.normal(), rng.normal()) * 0.1);
      }
  long checked = 0;
  std::vector<SphereState> sp;
  for (int step = 0; step < 9000; ++step) {
    w.step();
    if (step % 3) continue;
    // All pairs, swept along x (sorted; partners within the largest diameter).
    sp.clear();
    double r_max = 0.0;
    for (std::size_t a = 0; a < w.sphere_count(); ++a) {
      sp.push_back(w.sphere(a));
      r_max = std::max(r_max, sp.back().radius);
    }
    std::sort(sp.begin(), sp.end(), [](const auto& a, const auto& b) { return a.centre.x() < b.centre.x(); });
    long brute = 0;
    for (std::size_t a = 0; a < sp.size(); ++a)
      for (std::size_t b = a + 1; b < sp.size() && sp[b].centre.x() - sp[a].centre.x() < 2.0 * r_max; ++b)
        if (sp[a].particle != sp[b].particle &&
            (sp[a].centre - sp[b].centre).norm() < sp[a].radius + sp[b].radius)
          ++brute;
    ASSERT_EQ(w.cost().contacts, brute) << "step " << step;
    checked += brute;
  }
  EXPECT_GT(checked, 5000);  // a bed, not a dilute stream
  EXPECT_GT(w.cost().rebuilds, 5);
}

// A sphere flying fast at a wall from afar must meet it: the wall lists follow it in time.
TEST(DemWorld, FastSphereFarFromAWallStillHitsIt) {
  const auto s = demtest::settings(
      "dem:\n  gravity: [0, 0, 0]\n  threads: 1\nfeeder: {mass_flow: 0}\n"
      "particle_classes:\n  g: {feed_fraction: 1, shape: {kind: sphere}}\n");
  auto plate = box_part("plate", geometry::Role::Wall, Vec3(0, 0, 0), Vec3(0.1, 0.1, 0.0));
  World w(s, {plate}, geometry::Aabb{Vec3::Constant(-0.5), Vec3::Constant(0.5)}, std::nullopt, 1);
  const auto id = w.add_particle(0, w.class_shapes(0)[0], 0.006, Vec3(0, 0, 0.2),
                                 Eigen::Quaterniond::Identity(), Vec3(0, 0, -8.0));
  double lowest = 1.0;
  for (int k = 0; k < 4000; ++k) {
    w.step();
    lowest = std::min(lowest, w.particle(w.index_of(id)).position.z());
  }
  const auto p = w.particle(w.index_of(id));
  EXPECT_GT(p.velocity.z(), 0.0);        // it bounced
  EXPECT_GT(lowest, 0.003 - 0.0015);     // and never sank by half its radius
}

TEST(DemWorld, SameSeedSameThreadsIsBitIdentical) {
  MiniMachine m;
  const auto s = demtest::settings(mini_yaml(2));
  World a(s, m.parts, m.domain, m.feed, 11), b(s, m.parts, m.domain, m.feed, 11);
  for (int k = 0; k < 4000; ++k) a.step(), b.step();
  ASSERT_GT(a.particle_count(), 5u);
  EXPECT_TRUE(bit_equal(state_of(a), state_of(b)));
  World c(s, m.parts, m.domain, m.feed, 12);
  for (int k = 0; k < 4000; ++k) c.step();
  EXPECT_FALSE(bit_equal(state_of(a), state_of(c)));  // the seed matters
}

TEST(DemWorld, ResumedRunIsBitIdentical) {
  MiniMachine m;
  const auto s = demtest::settings(mini_yaml(2));
  World a(s, m.parts, m.domain, m.feed, 21);
  for (int k = 0; k < 5000; ++k) a.step();
  ArchiveWriter out;
  a.save_state(out);
  World b(s, m.parts, m.domain, m.feed, 21);
  ArchiveReader in(out.bytes());
  b.load_state(in);
  EXPECT_TRUE(in.at_end());
  std::vector<FateEvent> ea, eb;
  std::vector<FateEvent> all_a, all_b;
  for (int k = 0; k < 12000; ++k) {
    a.step(), b.step();
    a.take_fate_events(ea), b.take_fate_events(eb);
    all_a.insert(all_a.end(), ea.begin(), ea.end());
    all_b.insert(all_b.end(), eb.begin(), eb.end());
  }
  EXPECT_GT(a.records().size(), 20u);
  EXPECT_GT(all_a.size(), 3u);  // particles reached the hopper after the resume
  EXPECT_TRUE(bit_equal(state_of(a), state_of(b)));
  ASSERT_EQ(all_a.size(), all_b.size());
  for (std::size_t k = 0; k < all_a.size(); ++k) {
    EXPECT_EQ(all_a[k].id, all_b[k].id);
    EXPECT_EQ(all_a[k].time, all_b[k].time);
  }
  // Field by field: ParticleRecord has padding after class_index whose bytes nothing sets, so a
  // memcmp over the structs compared garbage (it failed about once in 20 runs).
  ASSERT_EQ(a.records().size(), b.records().size());
  const auto same = [](double x, double y) { return std::memcmp(&x, &y, sizeof x) == 0; };
  for (std::size_t k = 0; k < a.records().size(); ++k) {
    const auto &ra = a.records()[k], &rb = b.records()[k];
    EXPECT_EQ(ra.id, rb.id);
    EXPECT_EQ(ra.class_index, rb.class_index);
    EXPECT_TRUE(same(ra.mass, rb.mass)) << "record " << k;
    EXPECT_TRUE(same(ra.equivalent_diameter, rb.equivalent_diameter)) << "record " << k;
    EXPECT_TRUE(same(ra.inserted_at, rb.inserted_at)) << "record " << k;
    EXPECT_EQ(ra.fate, rb.fate);
    EXPECT_EQ(ra.hopper, rb.hopper);
    EXPECT_TRUE(same(ra.fate_time, rb.fate_time)) << "record " << k;
  }
}

TEST(DemWorld, FeederDeliversMassFlowPerClassWithoutOverlap) {
  MiniMachine m;
  const auto s = demtest::settings(mini_yaml(1));
  World w(s, m.parts, m.domain, m.feed, 31);
  std::size_t seen = 0;
  double max_mass = 0.0;
  while (w.time() < 0.2) {
    w.step();
    if (w.records().size() == seen) continue;
    // New particles: no overlap with any other particle's spheres.
    for (std::size_t k = 0; k < w.sphere_count(); ++k) {
      const auto a = w.sphere(k);
      if (a.particle_id < seen) continue;
      for (std::size_t j = 0; j < w.sphere_count(); ++j) {
        const auto b = w.sphere(j);
        if (b.particle_id == a.particle_id) continue;
        EXPECT_GE((a.centre - b.centre).norm(), a.radius + b.radius - 1e-6);
      }
    }
    seen = w.records().size();
  }
  double mass[2] = {0, 0};
  for (const auto& r : w.records()) {
    mass[r.class_index] += r.mass;
    max_mass = std::max(max_mass, r.mass);
    EXPECT_GE(r.equivalent_diameter, 0.004 - 1e-12);
    EXPECT_LE(r.equivalent_diameter, 0.008 + 1e-12);
  }
  // Owed mass is inserted at each 2 ms event: within one particle of the flow.
  const double t = std::floor(w.time() / 0.002 + 1e-9) * 0.002 + 0.002;
  EXPECT_NEAR(mass[0], 0.07 * t, max_mass);
  EXPECT_NEAR(mass[1], 0.03 * t, max_mass);
}

TEST(DemWorld, HopperAbsorbsAndDomainLoses) {
  MiniMachine m;
  const auto s = demtest::settings(demtest::two_classes("  threads: 1\n", "", 0.0));
  World w(s, m.parts, m.domain, std::nullopt, 1);
  const int sh = w.class_shapes(0)[0];
  const auto into = w.add_particle(0, sh, 0.006, Vec3(0.05, 0, -0.02),
                                   Eigen::Quaterniond::Identity(), Vec3(0, 0, -1));
  const auto away = w.add_particle(1, w.class_shapes(1)[0], 0.006, Vec3(0.2, 0, 0.05),
                                   Eigen::Quaterniond::Identity(), Vec3(3, 0, 0));
  std::vector<FateEvent> ev, all;
  while (w.time() < 0.2) {
    w.step();
    w.take_fate_events(ev);
    all.insert(all.end(), ev.begin(), ev.end());
  }
  ASSERT_EQ(all.size(), 2u);
  const FateEvent& lost = all[0].id == away ? all[0] : all[1];
  const FateEvent& absorbed = all[0].id == into ? all[0] : all[1];
  EXPECT_EQ(lost.fate, Fate::Lost);
  EXPECT_EQ(absorbed.fate, Fate::Absorbed);
  EXPECT_EQ(w.hopper_names()[absorbed.hopper], "accept");
  // Falls from -0.02 m at 1 m/s (+ gravity) to the hopper top at -0.04 m.
  EXPECT_NEAR(absorbed.time, (std::sqrt(1.0 + 2 * 9.81 * 0.02) - 1.0) / 9.81, 2e-5);
  EXPECT_EQ(w.records()[into].fate, Fate::Absorbed);
  EXPECT_EQ(w.records()[into].fate_time, absorbed.time);
  EXPECT_EQ(w.index_of(into), -1);  // removed at a rebuild since
  EXPECT_EQ(w.particle_count(), 0u);
}

TEST(DemWorld, AsymmetricClusterRotatesFreelyAndStably) {
  // Torque-free rotation of an asymmetric top near its unstable middle axis: the splitting keeps
  // |L| exactly and the energy to high accuracy (Dullweber et al. 1997).
  const auto s = demtest::settings(
      "dem:\n  gravity: [0, 0, 0]\n  threads: 1\nfeeder: {mass_flow: 0}\n"
      "particle_classes:\n  g: {feed_fraction: 1, shape: {kind: sphere}}\n");
  World w(s, {}, geometry::Aabb{Vec3::Constant(-1), Vec3::Constant(1)}, std::nullopt, 1);
  const int sh = w.add_shape({Sphere{Vec3(0, 0, 0), 0.003}, Sphere{Vec3(0.004, 0, 0), 0.002},
                              Sphere{Vec3(0, 0.0025, 0.001), 0.0015}});
  // Spin about the intermediate principal axis, slightly off: it flips over and over
  // (Dzhanibekov), a hard test for the rotation scheme.
  const Eigen::Quaterniond frame = w.shape(sh).frame;
  w.add_particle(0, sh, 1.0, Vec3::Zero(), Eigen::Quaterniond::Identity(), Vec3::Zero(),
                 frame * Vec3(2, 200, 2));
  const double e0 = w.kinetic_energy();
  auto L = [&] {
    const auto p = w.particle(0);
    const Eigen::Matrix3d R = p.orientation.toRotationMatrix();
    return Vec3(R * p.principal_inertia.cwiseProduct(R.transpose() * p.angular_velocity));
  };
  const Vec3 L0 = L();
  double worst = 0.0;
  for (int k = 0; k < 100000; ++k) {
    w.step();
    if (k % 1000 == 0) worst = std::max(worst, std::fabs(w.kinetic_energy() / e0 - 1.0));
  }
  EXPECT_LT((L() - L0).norm() / L0.norm(), 1e-9);
  EXPECT_LT(worst, 1e-4);
  // It did tumble: without torque, w is not fixed in space for an asymmetric body.
  // The intermediate axis turns against L (which stays put) during a flip.
  double least = 1.0;
  for (int k = 0; k < 20000; ++k) {
    w.step();
    least = std::min(least, (w.particle(0).orientation * Vec3::UnitY()).dot(L0.normalized()));
  }
  EXPECT_LT(least, 0.0);
}

TEST(DemWorld, ExternalLoadIsHeldAcrossRebuilds) {
  const auto s = demtest::settings(
      "dem:\n  gravity: [0, 0, 0]\n  threads: 1\nfeeder: {mass_flow: 0}\n"
      "particle_classes:\n  g: {feed_fraction: 1, shape: {kind: sphere}}\n");
  World w(s, {}, geometry::Aabb{Vec3::Constant(-1), Vec3::Constant(1)}, std::nullopt, 1);
  const int sh = w.class_shapes(0)[0];
  w.add_particle(0, sh, 0.006, Vec3(0.1, 0, 0), Eigen::Quaterniond::Identity(), Vec3::Zero());
  const auto id = w.add_particle(0, sh, 0.006, Vec3(-0.1, 0, 0), Eigen::Quaterniond::Identity(),
                                 Vec3::Zero());
  w.step();
  const long i = w.index_of(id);
  const double m = w.particle(i).mass;
  w.set_external_load(i, Vec3(0, m * 2.0, 0), Vec3::Zero());
  for (int k = 0; k < 10000; ++k) w.step();  // moves 1 cm: several rebuilds
  const auto p = w.particle(w.index_of(id));
  // The load enters the force of the next step; velocity Verlet then gives a (t - t_set - dt/2).
  EXPECT_NEAR(p.velocity.y(), 2.0 * (w.time() - 1.5e-5), 1e-9);
  EXPECT_GT(w.cost().rebuilds, 2);
}

TEST(DemWorld, OutputsVtkSeriesAndParticlesCsv) {
  MiniMachine m;
  const auto s = demtest::settings(mini_yaml(1));
  World w(s, m.parts, m.domain, m.feed, 41);
  const auto dir = std::filesystem::temp_directory_path() / "sortsim_dem_output_test";
  std::filesystem::remove_all(dir);
  VtkSeries series(dir.string());
  for (int f = 0; f < 3; ++f) {
    w.advance(0.01);
    series.write(w);
  }
  EXPECT_TRUE(std::filesystem::exists(dir / "spheres.pvd"));
  EXPECT_TRUE(std::filesystem::exists(dir / "spheres_000002.vtp"));
  EXPECT_TRUE(std::filesystem::exists(dir / "walls_000000.vtp"));
  EXPECT_FALSE(std::filesystem::exists(dir / "walls_000001.vtp"));  // static walls: once
  const std::string pvd = io::read_file((dir / "spheres.pvd").string());
  EXPECT_NE(pvd.find("spheres_000001.vtp"), std::string::npos);
  write_particles_csv(w, (dir / "particles.csv").string());
  std::ifstream csv(dir / "particles.csv");
  std::string header, line;
  std::getline(csv, header);
  EXPECT_EQ(header, "id,class,mass_kg,equivalent_diameter_m,inserted_at_s,fate,hopper,fate_time_s");
  int rows = 0;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, static_cast<int>(w.records().size()));
  std::filesystem::remove_all(dir);
}
