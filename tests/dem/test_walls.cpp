// Walls: a sphere resting on a triangle mesh feels the same support as on a plate, wherever it
// sits (face, edge, vertex); a sphere at the belt end feels one surface of belt + drum.
#include "dem_test_util.hpp"

#include "walls.hpp"
#include "sortsim/core/rng.hpp"

#include <gtest/gtest.h>

using namespace sortsim;
using namespace sortsim::dem;

namespace {

std::string yaml() {
  return "dem:\n  threads: 1\n  contact: {rolling: none}\nfeeder: {mass_flow: 0}\n"
         "particle_classes:\n  g: {feed_fraction: 1, shape: {kind: sphere}}\n";
}

// Flat square mesh z = 0, n x n cells of size h, each split in two triangles.
geometry::TriangleMesh flat_mesh(int n, double h) {
  geometry::TriangleMesh m;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) m.vertices.emplace_back((i - n / 2.0) * h, (j - n / 2.0) * h, 0.0);
  auto v = [&](int i, int j) { return j * (n + 1) + i; };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      m.triangles.emplace_back(v(i, j), v(i + 1, j), v(i + 1, j + 1));
      m.triangles.emplace_back(v(i, j), v(i + 1, j + 1), v(i, j + 1));
    }
  return m;
}

double resting_height(const geometry::Shape& floor, const Vec3& where) {
  World w(demtest::settings(yaml()), {[&] {
            geometry::Part p;
            p.name = "floor";
            p.shape = floor;
            p.material = "steel";
            return p;
          }()},
          geometry::Aabb{Vec3::Constant(-0.2), Vec3::Constant(0.2)}, std::nullopt, 1);
  w.add_particle(0, w.class_shapes(0)[0], 0.006, where + Vec3(0, 0, 0.003),
                 Eigen::Quaterniond::Identity(), Vec3::Zero());
  w.advance(0.15);
  return w.particle(0).position.z();
}

}  // namespace

TEST(DemWalls, MeshSupportsLikeAPlateOnFacesEdgesAndVertices) {
  geometry::Box plate;
  plate.half_extent = Vec3(0.1, 0.1, 0.0);
  const double ref = resting_height(plate, Vec3(0.001, 0.002, 0));
  const auto mesh = flat_mesh(8, 0.01);
  // On a face, on an edge shared by two triangles, on a vertex shared by six.
  for (const Vec3& at : {Vec3(0.0031, 0.0012, 0), Vec3(0.005, 0.005, 0), Vec3(0.01, 0.01, 0),
                         Vec3(0.0, 0.0049, 0)})
    EXPECT_NEAR(resting_height(mesh, at), ref, 1e-9) << at.transpose();
}

TEST(DemWalls, TriangleFeaturesAreClassified) {
  int f = -1;
  const Vec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  detail::closest_on_triangle(Vec3(0.2, 0.2, 1), a, b, c, f);
  EXPECT_EQ(f, 0);
  detail::closest_on_triangle(Vec3(0.5, -1, 1), a, b, c, f);
  EXPECT_EQ(f, 1);
  detail::closest_on_triangle(Vec3(1, 1, 1), a, b, c, f);
  EXPECT_EQ(f, 2);
  detail::closest_on_triangle(Vec3(-1, 0.5, 0), a, b, c, f);
  EXPECT_EQ(f, 3);
  detail::closest_on_triangle(Vec3(-1, -1, 0), a, b, c, f);
  EXPECT_EQ(f, 4);
}

TEST(DemWalls, BeltEndIsOneSurface) {
  // Belt box top z = 0 ending at x = 0 on a drum of radius 0.03 centred at z = -0.03. A sphere
  // at x = -0.5 mm rests on both shapes' surfaces; the drum's contact point lies inside the belt
  // box and must be dropped, so it rests exactly as on the belt alone.
  const double R = 0.03;
  geometry::Part belt, drum;
  geometry::Box bb;
  bb.centre = Vec3(-0.1, 0, -R);
  bb.half_extent = Vec3(0.1, 0.05, R);
  belt.name = "belt";
  belt.shape = bb;
  belt.material = "belt";
  geometry::Cylinder cy;
  cy.centre = Vec3(0, 0, -R);
  cy.axis = Vec3::UnitY();
  cy.radius = R;
  cy.half_length = 0.05;
  drum.name = "drum";
  drum.shape = cy;
  drum.material = "belt";
  auto height = [&](std::vector<geometry::Part> parts, double x) {
    World w(demtest::settings(yaml()), parts,
            geometry::Aabb{Vec3::Constant(-0.3), Vec3::Constant(0.3)}, std::nullopt, 1);
    w.set_gravity(Vec3(0, 0, -9.81));
    w.add_particle(0, w.class_shapes(0)[0], 0.006, Vec3(x, 0, 0.0031),
                   Eigen::Quaterniond::Identity(), Vec3::Zero());
    w.advance(0.02);  // settles before it rolls off
    return w.particle(0).position.z();
  };
  EXPECT_NEAR(height({belt, drum}, -0.0005), height({belt}, -0.0005), 1e-9);
}

// The belt's box has the identity as its axes and takes a shorter query (walls.cpp): it must
// give the general query's values, outside, inside, and on a plate.
TEST(DemWalls, AxisAlignedBoxQueryIsTheGeneralOne) {
  for (const double thickness : {0.02, 0.0}) {
    geometry::Box b;
    b.centre = Vec3(0.01, -0.02, 0.03);
    b.half_extent = Vec3(0.05, 0.04, thickness);
    geometry::Part part;
    part.name = "belt";
    part.role = geometry::Role::Belt;
    part.shape = b;
    detail::Walls walls;
    walls.build({part}, {}, [](const std::string&, const std::string&) { return 0; });
    ASSERT_TRUE(walls.elements()[0].axis_aligned);
    Rng rng(9, 9);
    for (int k = 0; k < 2000; ++k) {
      const Vec3 p = b.centre + Vec3(rng.uniform(-0.08, 0.08), rng.uniform(-0.07, 0.07),
                                     rng.uniform(-0.05, 0.05));
      const detail::WallHit h = walls.query(0, p);
      const geometry::SurfacePoint sp = geometry::closest_surface_point(b, p);
      ASSERT_EQ(h.distance, sp.distance) << p.transpose();
      for (int d = 0; d < 3; ++d) {
        ASSERT_EQ(h.point[d], sp.point[d]) << p.transpose();
        ASSERT_EQ(h.normal[d], sp.normal[d]) << p.transpose();
      }
    }
  }
}
