// Solid shapes of the machine, shared by every part: the DEM uses them as walls (closest surface
// point), the air solver as solid cells (inside test), the camera draws their triangles. One
// description, three uses: the machine (sorter/) builds a list of Parts and hands it to all of them.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <limits>
#include <string>
#include <variant>
#include <vector>

namespace sortsim::geometry {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

struct Aabb {
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 hi = Vec3::Constant(-std::numeric_limits<double>::infinity());
  void extend(const Vec3& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  void extend(const Aabb& b) {
    lo = lo.cwiseMin(b.lo);
    hi = hi.cwiseMax(b.hi);
  }
  bool contains(const Vec3& p) const {
    return (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all();
  }
  bool valid() const { return (lo.array() <= hi.array()).all(); }
  Aabb inflated(double r) const { return {lo.array() - r, hi.array() + r}; }
};

// Closest point on a shape's surface to a query point.
struct SurfacePoint {
  Vec3 point;              // on the surface
  Vec3 normal;             // unit, pointing from the surface towards the query point (outward)
  double distance = 0.0;   // signed: > 0 outside, < 0 inside (solids); >= 0 for open surfaces
};

// Oriented box; a box with half_extent.z() == 0 is a plate (finite plane, two-sided).
// Local axes are the columns of `axes` (orthonormal); half_extent in those axes.
struct Box {
  Vec3 centre = Vec3::Zero();
  Mat3 axes = Mat3::Identity();
  Vec3 half_extent = Vec3::Zero();
};

// Finite solid cylinder (the belt's end drum): axis through `centre` along unit `axis`.
struct Cylinder {
  Vec3 centre = Vec3::Zero();
  Vec3 axis = Vec3::UnitY();
  double radius = 0.0;
  double half_length = 0.0;
};

// Triangle surface (STL import). Closed meshes also answer inside tests.
struct TriangleMesh {
  std::vector<Vec3> vertices;
  std::vector<Eigen::Vector3i> triangles;
  bool closed = false;
};

using Shape = std::variant<Box, Cylinder, TriangleMesh>;

// Rigid surface motion: v(p) = linear + angular x (p - centre). The belt surface is `linear`
// along the belt; the drum is `angular` about its axis. The shape itself does not move.
struct SurfaceMotion {
  Vec3 linear = Vec3::Zero();
  Vec3 angular = Vec3::Zero();
  Vec3 centre = Vec3::Zero();
  Vec3 velocity_at(const Vec3& p) const { return linear + angular.cross(p - centre); }
  bool moving() const { return linear.squaredNorm() > 0 || angular.squaredNorm() > 0; }
};

// What a part is for, so each consumer can pick what concerns it.
enum class Role {
  Wall,      // solid: DEM contact, solid air cells, drawn
  Belt,      // solid with surface motion
  Splitter,  // solid plate separating the hoppers
  Hopper,    // region that absorbs particles (not solid)
};

struct Part {
  std::string name;
  Role role = Role::Wall;
  Shape shape;
  SurfaceMotion motion;
  std::string material;    // DEM wall material name (ignored for hoppers)
  bool visible = true;     // drawn by the cameras
};

SurfacePoint closest_surface_point(const Shape& s, const Vec3& p);
SurfacePoint closest_surface_point(const Box& b, const Vec3& p);
// The same in the box's own frame: `local` is the query point relative to the centre along the
// box's axes; point and normal come back in that frame (what a box with the identity as its axes
// needs, without the rotations).
SurfacePoint closest_surface_point_in_frame(const Vec3& half_extent, const Vec3& local);
SurfacePoint closest_surface_point(const Cylinder& c, const Vec3& p);
SurfacePoint closest_surface_point(const TriangleMesh& m, const Vec3& p);  // O(triangles)

// Inside the solid (boxes with zero thickness and open meshes: never).
bool contains(const Shape& s, const Vec3& p);
Aabb bounds(const Shape& s);

// Triangles for drawing (cylinders tessellated with `segments` around).
TriangleMesh triangulate(const Shape& s, int segments = 48);

// Binary or ASCII STL; throws std::runtime_error naming the file on bad input. Scales by `scale`
// (STL files are often in mm: scale 1e-3).
TriangleMesh read_stl(const std::string& path, double scale = 1.0);

// Closest point on triangle (a, b, c) to p (Ericson, Real-Time Collision Detection, 5.1.5).
Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

}  // namespace sortsim::geometry
