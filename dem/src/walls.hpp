// Walls of the DEM: the machine's parts as contact elements (boxes and plates, cylinders, the
// triangles of meshes), their surface motion (belt, drum) and prescribed rigid motion, and the
// hopper regions. Contact geometry is resolved here, before the force law runs:
//   - a contact point strictly inside another solid part is not on the surface of the union
//     (belt box + drum), so that contact is dropped: a sphere at the belt end feels one surface;
//   - a sphere touching several triangles of one mesh keeps one contact per surface feature:
//     face contacts count, edge/vertex contacts that share a vertex with a deeper accepted
//     contact are shadows of it and are dropped, and of two adjacent face contacts whose normals
//     differ by less than 20 degrees only the deeper counts (a finely meshed smooth surface).
#pragma once

#include "contact_model.hpp"
#include "sortsim/core/geometry.hpp"
#include "sortsim/dem/settings.hpp"

#include <Eigen/Geometry>

#include <functional>
#include <string>
#include <vector>

namespace sortsim::dem::detail {

using geometry::Aabb;

enum class ElementKind : int { Box, Cylinder, Triangle };

struct WallElement {
  ElementKind kind = ElementKind::Box;
  int part = 0;
  geometry::Box box;
  geometry::Cylinder cylinder;
  Vec3 a = Vec3::Zero(), b = Vec3::Zero(), c = Vec3::Zero();  // triangle, reference pose
  int vertex[3] = {-1, -1, -1};
  Aabb bounds;                 // reference pose
  bool axis_aligned = false;   // a box with the identity as its axes (the belt): a shorter query
};

struct WallPart {
  std::string name;
  geometry::Role role = geometry::Role::Wall;
  geometry::Shape shape;
  geometry::SurfaceMotion surface;
  int type = 0;                // material type index
  bool solid = false;          // has an inside (thick box, cylinder, closed mesh)
  bool moving = false;         // prescribed rigid motion
  WallMotion motion;
  double motion_radius = 0.0;  // farthest point from motion.centre
  std::vector<int> union_partners;
  int first_element = 0, element_count = 0;
  Aabb bounds;
};

struct WallHit {
  Vec3 point = Vec3::Zero();
  Vec3 normal = Vec3::UnitZ();
  double distance = 0.0;
  int feature = 0;  // triangles: 0 face, 1 edge ab, 2 edge bc, 3 edge ca, 4..6 vertex a, b, c
};

struct Hopper {
  std::string name;
  geometry::Shape shape;
  Aabb bounds;
};

// Scratch for resolving one sphere's mesh contacts (per thread, reused).
struct MeshScratch {
  struct Item {
    int k;
    double distance;
    int part;
    int feature;
    int vertices[3];
    int nvert;
    Vec3 normal;
  };
  std::vector<Item> items;
  std::vector<int> accepted;
};

class Walls {
 public:
  // `material_type(name)` gives the type index of a wall material or throws config::Error.
  void build(const std::vector<geometry::Part>& parts, const std::vector<WallMotion>& motions,
             const std::function<int(const std::string& part, const std::string& material)>&
                 material_type);
  void set_time(double t);
  double time() const { return time_; }
  bool any_moving() const { return any_moving_; }

  WallHit query(int element, const Vec3& p) const;
  // Surface velocity and angular velocity of part `part` at current point `x`.
  void kinematics(int part, const Vec3& x, double v[3], double w[3]) const;
  Aabb current_bounds(int element) const;
  // Upper bound of how far any point of a moving part has moved between times t0 and now.
  double displacement_since(double t0) const;
  int hopper_containing(const Vec3& p) const;

  // Contacts of sphere `s` (centre + radius `p`) with elements[elem[0..n)], into out[0..n).
  void resolve(const P4& p, int s, const int* elem, int n, WallContact* out,
               MeshScratch& scratch) const;

  std::vector<geometry::Part> current_parts() const;

  const std::vector<WallElement>& elements() const { return elements_; }
  const std::vector<WallPart>& parts() const { return parts_; }
  const std::vector<Hopper>& hoppers() const { return hoppers_; }

 private:
  struct Pose {
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    Vec3 d = Vec3::Zero();
    Vec3 d_dot = Vec3::Zero();
  };
  Pose pose_at(const WallPart& p, double t) const;
  WallHit query_reference(const WallElement& e, const Vec3& p) const;
  bool strictly_inside(int part, const Vec3& x) const;

  std::vector<WallElement> elements_;
  std::vector<WallPart> parts_;
  std::vector<Pose> pose_;  // per part, at time_
  std::vector<Hopper> hoppers_;
  double time_ = 0.0;
  bool any_moving_ = false;
};

// Closest point on triangle (a, b, c) with the feature it lies on (Ericson, Real-Time Collision
// Detection, 5.1.5, with the Voronoi region kept).
Vec3 closest_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c, int& feature);

}  // namespace sortsim::dem::detail
