#include "walls.hpp"

#include "sortsim/core/config.hpp"

#include <algorithm>
#include <cmath>
#include <variant>

namespace sortsim::dem::detail {

namespace {
constexpr double kInsideTolerance = 1e-9;  // m: a point this far inside a solid is hidden
const double kParallelFaces = std::cos(20.0 * M_PI / 180.0);

Aabb box_of_points(const std::vector<Vec3>& pts) {
  Aabb b;
  for (const auto& p : pts) b.extend(p);
  return b;
}
}  // namespace

Vec3 closest_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c, int& feature) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return feature = 4, a;
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return feature = 5, b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return feature = 1, Vec3(a + ab * (d1 / (d1 - d3)));
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return feature = 6, c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return feature = 3, Vec3(a + ac * (d2 / (d2 - d6)));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0)
    return feature = 2, Vec3(b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))));
  const double denom = 1.0 / (va + vb + vc);
  feature = 0;
  return a + ab * (vb * denom) + ac * (vc * denom);
}

void Walls::build(const std::vector<geometry::Part>& parts, const std::vector<WallMotion>& motions,
                  const std::function<int(const std::string&, const std::string&)>& material_type) {
  elements_.clear();
  parts_.clear();
  hoppers_.clear();
  for (const auto& p : parts) {
    if (p.role == geometry::Role::Hopper) {
      hoppers_.push_back({p.name, p.shape, geometry::bounds(p.shape)});
      continue;
    }
    WallPart w;
    w.name = p.name;
    w.role = p.role;
    w.shape = p.shape;
    w.surface = p.motion;
    w.type = material_type(p.name, p.material);
    w.bounds = geometry::bounds(p.shape);
    w.first_element = static_cast<int>(elements_.size());
    const int part_index = static_cast<int>(parts_.size());
    if (const auto* b = std::get_if<geometry::Box>(&p.shape)) {
      WallElement e;
      e.kind = ElementKind::Box;
      e.part = part_index;
      e.box = *b;
      e.axis_aligned = b->axes == geometry::Mat3::Identity();
      e.bounds = w.bounds;
      w.solid = b->half_extent.minCoeff() > 0.0;
      elements_.push_back(e);
    } else if (const auto* c = std::get_if<geometry::Cylinder>(&p.shape)) {
      WallElement e;
      e.kind = ElementKind::Cylinder;
      e.part = part_index;
      e.cylinder = *c;
      e.bounds = w.bounds;
      w.solid = true;
      elements_.push_back(e);
    } else if (const auto* m = std::get_if<geometry::TriangleMesh>(&p.shape)) {
      w.solid = m->closed;
      for (const auto& t : m->triangles) {
        WallElement e;
        e.kind = ElementKind::Triangle;
        e.part = part_index;
        e.a = m->vertices[t[0]];
        e.b = m->vertices[t[1]];
        e.c = m->vertices[t[2]];
        for (int k = 0; k < 3; ++k) e.vertex[k] = t[k];
        e.bounds = box_of_points({e.a, e.b, e.c});
        if ((e.b - e.a).cross(e.c - e.a).norm() <= 0.0) continue;  // degenerate facet
        elements_.push_back(e);
      }
    }
    w.element_count = static_cast<int>(elements_.size()) - w.first_element;
    parts_.push_back(w);
  }
  for (const auto& m : motions) {
    auto it = std::find_if(parts_.begin(), parts_.end(),
                           [&](const WallPart& w) { return w.name == m.part; });
    if (it == parts_.end()) {
      std::string valid;
      for (const auto& w : parts_) valid += (valid.empty() ? "" : ", ") + w.name;
      throw config::Error(m.where, "dem.wall_motion." + m.part, "a wall part among: " + valid,
                          "'" + m.part + "'");
    }
    it->moving = true;
    it->motion = m;
    // Farthest point of the part from the centre of rotation bounds its rotational sweep.
    const Aabb& b = it->bounds;
    for (int k = 0; k < 8; ++k) {
      const Vec3 corner((k & 1) ? b.hi.x() : b.lo.x(), (k & 2) ? b.hi.y() : b.lo.y(),
                        (k & 4) ? b.hi.z() : b.lo.z());
      it->motion_radius = std::max(it->motion_radius, (corner - m.centre).norm());
    }
  }
  any_moving_ = std::any_of(parts_.begin(), parts_.end(), [](const WallPart& w) { return w.moving; });
  // Union partners: solids whose inside can hide this part's contact points.
  for (std::size_t i = 0; i < parts_.size(); ++i)
    for (std::size_t j = 0; j < parts_.size(); ++j) {
      if (i == j || !parts_[j].solid) continue;
      if (parts_[i].moving || parts_[j].moving) continue;  // moving solids: no union test
      const Aabb a = parts_[i].bounds.inflated(1e-6), b = parts_[j].bounds;
      if ((a.lo.array() <= b.hi.array()).all() && (b.lo.array() <= a.hi.array()).all())
        parts_[i].union_partners.push_back(static_cast<int>(j));
    }
  pose_.assign(parts_.size(), Pose{});
  set_time(0.0);
}

Walls::Pose Walls::pose_at(const WallPart& p, double t) const {
  Pose q;
  if (!p.moving) return q;
  const WallMotion& m = p.motion;
  const double w = m.angular_velocity.norm();
  if (w > 0.0) q.R = Eigen::AngleAxisd(w * t, m.angular_velocity / w).toRotationMatrix();
  const double ph = 2.0 * M_PI * m.frequency * t;
  q.d = m.velocity * t + m.amplitude * std::sin(ph);
  q.d_dot = m.velocity + m.amplitude * (2.0 * M_PI * m.frequency * std::cos(ph));
  return q;
}

void Walls::set_time(double t) {
  time_ = t;
  if (!any_moving_) return;
  for (std::size_t i = 0; i < parts_.size(); ++i) pose_[i] = pose_at(parts_[i], t);
}

WallHit Walls::query_reference(const WallElement& e, const Vec3& p) const {
  WallHit h;
  switch (e.kind) {
    case ElementKind::Box: {
      // The belt's box has the identity as its axes: its frame is the world's but for the centre.
      const auto sp = e.axis_aligned
                          ? geometry::closest_surface_point_in_frame(e.box.half_extent, p - e.box.centre)
                          : geometry::closest_surface_point(e.box, p);
      h.point = e.axis_aligned ? Vec3(e.box.centre + sp.point) : sp.point;
      h.normal = sp.normal;
      h.distance = sp.distance;
      break;
    }
    case ElementKind::Cylinder: {
      const auto sp = geometry::closest_surface_point(e.cylinder, p);
      h.point = sp.point;
      h.normal = sp.normal;
      h.distance = sp.distance;
      break;
    }
    case ElementKind::Triangle: {
      h.point = closest_on_triangle(p, e.a, e.b, e.c, h.feature);
      const Vec3 d = p - h.point;
      h.distance = d.norm();
      h.normal = h.distance > 0.0 ? Vec3(d / h.distance)
                                  : Vec3((e.b - e.a).cross(e.c - e.a).normalized());
      break;
    }
  }
  return h;
}

WallHit Walls::query(int element, const Vec3& p) const {
  const WallElement& e = elements_[element];
  const WallPart& w = parts_[e.part];
  if (!w.moving) return query_reference(e, p);
  const Pose& q = pose_[e.part];
  const Vec3& c = w.motion.centre;
  WallHit h = query_reference(e, c + q.R.transpose() * (p - c - q.d));
  h.point = c + q.d + q.R * (h.point - c);
  h.normal = q.R * h.normal;
  return h;
}

void Walls::kinematics(int part, const Vec3& x, double v[3], double w[3]) const {
  const WallPart& p = parts_[part];
  if (!p.moving) {
    const Vec3 u = p.surface.velocity_at(x);
    for (int k = 0; k < 3; ++k) v[k] = u[k], w[k] = p.surface.angular[k];
    return;
  }
  const Pose& q = pose_[part];
  const Vec3& c = p.motion.centre;
  const Vec3 x0 = c + q.R.transpose() * (x - c - q.d);
  const Vec3 u = q.d_dot + p.motion.angular_velocity.cross(x - c - q.d) +
                 q.R * p.surface.velocity_at(x0);
  const Vec3 om = p.motion.angular_velocity + q.R * p.surface.angular;
  for (int k = 0; k < 3; ++k) v[k] = u[k], w[k] = om[k];
}

Aabb Walls::current_bounds(int element) const {
  const WallElement& e = elements_[element];
  const WallPart& w = parts_[e.part];
  if (!w.moving) return e.bounds;
  const Pose& q = pose_[e.part];
  const Vec3& c = w.motion.centre;
  Aabb out;
  for (int k = 0; k < 8; ++k) {
    const Vec3 corner((k & 1) ? e.bounds.hi.x() : e.bounds.lo.x(),
                      (k & 2) ? e.bounds.hi.y() : e.bounds.lo.y(),
                      (k & 4) ? e.bounds.hi.z() : e.bounds.lo.z());
    out.extend(Vec3(c + q.d + q.R * (corner - c)));
  }
  return out;
}

double Walls::displacement_since(double t0) const {
  double worst = 0.0;
  for (std::size_t i = 0; i < parts_.size(); ++i) {
    const WallPart& p = parts_[i];
    if (!p.moving) continue;
    const Pose a = pose_at(p, t0);
    const Pose& b = pose_[i];
    // Rotation by angle phi moves a point at distance r by at most phi r.
    const double angle = Eigen::AngleAxisd(a.R.transpose() * b.R).angle();
    worst = std::max(worst, (b.d - a.d).norm() + angle * p.motion_radius);
  }
  return worst;
}

bool Walls::strictly_inside(int part, const Vec3& x) const {
  const WallPart& w = parts_[part];
  if (!w.bounds.contains(x)) return false;
  if (const auto* m = std::get_if<geometry::TriangleMesh>(&w.shape)) {
    if (!geometry::contains(w.shape, x)) return false;
    return geometry::closest_surface_point(*m, x).distance > kInsideTolerance;
  }
  return geometry::closest_surface_point(w.shape, x).distance < -kInsideTolerance;
}

int Walls::hopper_containing(const Vec3& p) const {
  for (std::size_t h = 0; h < hoppers_.size(); ++h)
    if (hoppers_[h].bounds.contains(p) && geometry::contains(hoppers_[h].shape, p))
      return static_cast<int>(h);
  return -1;
}

void Walls::resolve(const P4& sp, int s, const int* elem, int n, WallContact* out,
                    MeshScratch& scratch) const {
  const Vec3 centre(sp.x, sp.y, sp.z);
  scratch.items.clear();
  for (int k = 0; k < n; ++k) {
    WallContact& c = out[k];
    c.sphere = -1;
    const WallElement& e = elements_[elem[k]];
    const WallHit h = query(elem[k], centre);
    const double overlap = sp.w - h.distance;
    if (overlap <= 0.0) continue;
    const WallPart& w = parts_[e.part];
    bool hidden = false;
    for (int q : w.union_partners)
      if (strictly_inside(q, h.point)) {
        hidden = true;
        break;
      }
    if (hidden) continue;
    c.sphere = s;
    c.type = w.type;
    c.overlap = overlap;
    for (int d = 0; d < 3; ++d) c.normal[d] = h.normal[d];
    kinematics(e.part, h.point, c.wall_velocity, c.wall_omega);
    if (e.kind == ElementKind::Triangle) {
      MeshScratch::Item it;
      it.k = k;
      it.distance = h.distance;
      it.part = e.part;
      it.feature = h.feature;
      it.normal = h.normal;
      static const int verts[7][3] = {{0, 1, 2}, {0, 1, -1}, {1, 2, -1}, {2, 0, -1},
                                      {0, -1, -1}, {1, -1, -1}, {2, -1, -1}};
      it.nvert = 0;
      for (int q = 0; q < 3; ++q)
        if (verts[h.feature][q] >= 0) it.vertices[it.nvert++] = e.vertex[verts[h.feature][q]];
      scratch.items.push_back(it);
    }
  }
  if (scratch.items.size() < 2) return;
  // Deepest first; ties broken by candidate order, so the choice is deterministic.
  std::sort(scratch.items.begin(), scratch.items.end(),
            [](const MeshScratch::Item& a, const MeshScratch::Item& b) {
              return a.distance != b.distance ? a.distance < b.distance : a.k < b.k;
            });
  scratch.accepted.clear();
  for (std::size_t i = 0; i < scratch.items.size(); ++i) {
    const auto& it = scratch.items[i];
    bool keep = true;
    for (int ai : scratch.accepted) {
      const auto& acc = scratch.items[ai];
      if (acc.part != it.part) continue;
      const WallElement& te = elements_[elem[acc.k]];
      bool shares = false;
      for (int q = 0; q < it.nvert && !shares; ++q)
        for (int r = 0; r < 3; ++r)
          if (te.vertex[r] == it.vertices[q]) shares = true;
      if (!shares) continue;
      if (it.feature != 0 || acc.normal.dot(it.normal) > kParallelFaces) {
        keep = false;
        break;
      }
    }
    if (keep)
      scratch.accepted.push_back(static_cast<int>(i));
    else
      out[it.k].sphere = -1;
  }
}

std::vector<geometry::Part> Walls::current_parts() const {
  std::vector<geometry::Part> out;
  for (std::size_t i = 0; i < parts_.size(); ++i) {
    const WallPart& w = parts_[i];
    geometry::Part p;
    p.name = w.name;
    p.role = w.role;
    p.motion = w.surface;
    p.shape = w.shape;
    if (w.moving) {
      const Pose& q = pose_[i];
      const Vec3& c = w.motion.centre;
      auto move = [&](const Vec3& x) { return Vec3(c + q.d + q.R * (x - c)); };
      std::visit(
          [&](auto& s) {
            using T = std::decay_t<decltype(s)>;
            if constexpr (std::is_same_v<T, geometry::Box>) {
              s.centre = move(s.centre);
              s.axes = q.R * s.axes;
            } else if constexpr (std::is_same_v<T, geometry::Cylinder>) {
              s.centre = move(s.centre);
              s.axis = q.R * s.axis;
            } else {
              for (auto& v : s.vertices) v = move(v);
            }
          },
          p.shape);
    }
    out.push_back(p);
  }
  return out;
}

}  // namespace sortsim::dem::detail
