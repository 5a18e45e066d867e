#include "sortsim/core/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <tuple>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace sortsim::geometry {

namespace {
template <class... Ts>
struct overloaded : Ts... {
  using Ts::operator()...;
};
template <class... Ts>
overloaded(Ts...) -> overloaded<Ts...>;

Vec3 any_perpendicular(const Vec3& n) {
  Vec3 t = std::fabs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  return (t - n * n.dot(t)).normalized();
}
}  // namespace

SurfacePoint closest_surface_point_in_frame(const Vec3& h, const Vec3& local) {
  const Vec3 clamped = local.cwiseMax(-h).cwiseMin(h);
  SurfacePoint sp;
  if ((local - clamped).squaredNorm() > 0.0) {  // outside
    const Vec3 d = local - clamped;
    sp.distance = d.norm();
    sp.point = clamped;
    sp.normal = d / sp.distance;
    return sp;
  }
  // Inside (or on a plate): push out through the nearest face.
  int axis = 0;
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) {
    const double gap = h[i] - std::fabs(local[i]);
    if (gap < best) {
      best = gap;
      axis = i;
    }
  }
  const double side = local[axis] >= 0.0 ? 1.0 : -1.0;
  sp.point = local;
  sp.point[axis] = side * h[axis];
  sp.normal = Vec3::Zero();
  sp.normal[axis] = side;
  sp.distance = -best;
  return sp;
}

SurfacePoint closest_surface_point(const Box& b, const Vec3& p) {
  SurfacePoint sp = closest_surface_point_in_frame(b.half_extent, b.axes.transpose() * (p - b.centre));
  sp.point = b.centre + b.axes * sp.point;
  sp.normal = b.axes * sp.normal;
  return sp;
}

SurfacePoint closest_surface_point(const Cylinder& c, const Vec3& p) {
  const Vec3 rel = p - c.centre;
  const double t = rel.dot(c.axis);
  Vec3 radial = rel - t * c.axis;
  const double r = radial.norm();
  const Vec3 e_r = r > 0.0 ? Vec3(radial / r) : any_perpendicular(c.axis);
  const double dr = r - c.radius;          // > 0 outside the mantle
  const double dt = std::fabs(t) - c.half_length;  // > 0 beyond an end cap
  const double side = t >= 0.0 ? 1.0 : -1.0;
  SurfacePoint sp;
  if (dr > 0.0 && dt > 0.0) {  // beyond the rim circle
    sp.point = c.centre + side * c.half_length * c.axis + c.radius * e_r;
    const Vec3 d = p - sp.point;
    sp.distance = d.norm();
    sp.normal = d / sp.distance;
  } else if (dr > 0.0) {  // outside the mantle
    sp.point = c.centre + t * c.axis + c.radius * e_r;
    sp.distance = dr;
    sp.normal = e_r;
  } else if (dt > 0.0) {  // beyond an end cap
    sp.point = c.centre + side * c.half_length * c.axis + radial;
    sp.distance = dt;
    sp.normal = side * c.axis;
  } else if (dr > dt) {  // inside, nearest the mantle
    sp.point = c.centre + t * c.axis + c.radius * e_r;
    sp.distance = dr;
    sp.normal = e_r;
  } else {  // inside, nearest a cap
    sp.point = c.centre + side * c.half_length * c.axis + radial;
    sp.distance = dt;
    sp.normal = side * c.axis;
  }
  return sp;
}

Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return a;
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return a + ab * (d1 / (d1 - d3));
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return a + ac * (d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0)
    return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

SurfacePoint closest_surface_point(const TriangleMesh& m, const Vec3& p) {
  SurfacePoint best;
  best.distance = std::numeric_limits<double>::infinity();
  for (const auto& t : m.triangles) {
    const Vec3 q = closest_point_on_triangle(p, m.vertices[t[0]], m.vertices[t[1]], m.vertices[t[2]]);
    const double d = (p - q).norm();
    if (d < best.distance) {
      best.distance = d;
      best.point = q;
      const Vec3 face_n =
          (m.vertices[t[1]] - m.vertices[t[0]]).cross(m.vertices[t[2]] - m.vertices[t[0]]);
      best.normal = d > 0.0 ? Vec3((p - q) / d) : face_n.normalized();
    }
  }
  return best;
}

SurfacePoint closest_surface_point(const Shape& s, const Vec3& p) {
  return std::visit([&](const auto& x) { return closest_surface_point(x, p); }, s);
}

bool contains(const Shape& s, const Vec3& p) {
  return std::visit(
      overloaded{
          [&](const Box& b) {
            if (b.half_extent.minCoeff() <= 0.0) return false;
            const Vec3 local = b.axes.transpose() * (p - b.centre);
            return (local.cwiseAbs().array() <= b.half_extent.array()).all();
          },
          [&](const Cylinder& c) {
            const Vec3 rel = p - c.centre;
            const double t = rel.dot(c.axis);
            return std::fabs(t) <= c.half_length && (rel - t * c.axis).norm() <= c.radius;
          },
          [&](const TriangleMesh& m) {
            if (!m.closed) return false;
            // Parity of crossings of a ray along a slightly skewed direction (avoids edges).
            const Vec3 dir = Vec3(1.0, 1e-3 * std::sqrt(2.0), 1e-3 * std::sqrt(3.0)).normalized();
            int crossings = 0;
            for (const auto& t : m.triangles) {
              const Vec3 &a = m.vertices[t[0]], &b = m.vertices[t[1]], &c = m.vertices[t[2]];
              const Vec3 e1 = b - a, e2 = c - a, h = dir.cross(e2);
              const double det = e1.dot(h);
              if (std::fabs(det) < 1e-300) continue;
              const double f = 1.0 / det;
              const Vec3 s = p - a;
              const double u = f * s.dot(h);
              if (u < 0.0 || u > 1.0) continue;
              const Vec3 q = s.cross(e1);
              const double v = f * dir.dot(q);
              if (v < 0.0 || u + v > 1.0) continue;
              if (f * e2.dot(q) > 0.0) ++crossings;
            }
            return (crossings % 2) == 1;
          },
      },
      s);
}

Aabb bounds(const Shape& s) {
  return std::visit(
      overloaded{
          [](const Box& b) {
            Aabb a;
            const Vec3 ext = b.axes.cwiseAbs() * b.half_extent;
            a.lo = b.centre - ext;
            a.hi = b.centre + ext;
            return a;
          },
          [](const Cylinder& c) {
            Aabb a;
            // Each axis: half-length * |axis_i| + radius * sqrt(1 - axis_i^2).
            Vec3 ext;
            for (int i = 0; i < 3; ++i)
              ext[i] = c.half_length * std::fabs(c.axis[i]) +
                       c.radius * std::sqrt(std::max(0.0, 1.0 - c.axis[i] * c.axis[i]));
            a.lo = c.centre - ext;
            a.hi = c.centre + ext;
            return a;
          },
          [](const TriangleMesh& m) {
            Aabb a;
            for (const auto& v : m.vertices) a.extend(v);
            return a;
          },
      },
      s);
}

TriangleMesh triangulate(const Shape& s, int segments) {
  return std::visit(
      overloaded{
          [](const Box& b) {
            TriangleMesh m;
            const bool plate = b.half_extent.z() <= 0.0;
            for (int i = 0; i < 8; ++i) {
              const Vec3 sgn((i & 1) ? 1 : -1, (i & 2) ? 1 : -1, (i & 4) ? 1 : -1);
              m.vertices.push_back(b.centre + b.axes * sgn.cwiseProduct(b.half_extent));
            }
            const int faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                     {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
            for (int f = 0; f < 6; ++f) {
              if (plate && f >= 2) break;  // a plate is its two faces
              m.triangles.emplace_back(faces[f][0], faces[f][1], faces[f][2]);
              m.triangles.emplace_back(faces[f][0], faces[f][2], faces[f][3]);
            }
            m.closed = !plate;
            return m;
          },
          [segments](const Cylinder& c) {
            TriangleMesh m;
            const Vec3 u = any_perpendicular(c.axis), v = c.axis.cross(u);
            for (int k = 0; k < segments; ++k) {
              const double a = 2.0 * M_PI * k / segments;
              const Vec3 r = c.radius * (std::cos(a) * u + std::sin(a) * v);
              m.vertices.push_back(c.centre - c.half_length * c.axis + r);
              m.vertices.push_back(c.centre + c.half_length * c.axis + r);
            }
            const int n0 = static_cast<int>(m.vertices.size());
            m.vertices.push_back(c.centre - c.half_length * c.axis);
            m.vertices.push_back(c.centre + c.half_length * c.axis);
            for (int k = 0; k < segments; ++k) {
              const int a0 = 2 * k, a1 = 2 * k + 1, b0 = 2 * ((k + 1) % segments),
                        b1 = b0 + 1;
              m.triangles.emplace_back(a0, b0, b1);
              m.triangles.emplace_back(a0, b1, a1);
              m.triangles.emplace_back(n0, b0, a0);
              m.triangles.emplace_back(n0 + 1, a1, b1);
            }
            m.closed = true;
            return m;
          },
          [](const TriangleMesh& m) { return m; },
      },
      s);
}

TriangleMesh read_stl(const std::string& path, double scale) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open STL file '" + path + "'");
  std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  TriangleMesh m;
  auto add = [&](const Vec3& a, const Vec3& b, const Vec3& c) {
    const int i = static_cast<int>(m.vertices.size());
    m.vertices.push_back(a * scale);
    m.vertices.push_back(b * scale);
    m.vertices.push_back(c * scale);
    m.triangles.emplace_back(i, i + 1, i + 2);
  };
  bool binary = false;
  if (data.size() >= 84) {
    std::uint32_t n;
    std::memcpy(&n, data.data() + 80, 4);
    binary = (84 + 50ull * n == data.size());
  }
  if (binary) {
    std::uint32_t n;
    std::memcpy(&n, data.data() + 80, 4);
    for (std::uint32_t t = 0; t < n; ++t) {
      float f[12];
      std::memcpy(f, data.data() + 84 + 50ull * t, sizeof f);
      add(Vec3(f[3], f[4], f[5]), Vec3(f[6], f[7], f[8]), Vec3(f[9], f[10], f[11]));
    }
  } else {
    if (data.compare(0, 5, "solid") != 0)
      throw std::runtime_error("STL file '" + path +
                               "': neither binary (size mismatch) nor ASCII ('solid' header)");
    std::istringstream ss(data);
    std::string word;
    std::vector<Vec3> pending;
    int line_hint = 0;
    while (ss >> word) {
      if (word == "vertex") {
        Vec3 v;
        if (!(ss >> v.x() >> v.y() >> v.z()))
          throw std::runtime_error("STL file '" + path + "': bad vertex after facet " +
                                   std::to_string(line_hint));
        pending.push_back(v);
      } else if (word == "endfacet") {
        if (pending.size() != 3)
          throw std::runtime_error("STL file '" + path + "': facet " + std::to_string(line_hint) +
                                   " has " + std::to_string(pending.size()) +
                                   " vertices, expected 3");
        add(pending[0], pending[1], pending[2]);
        pending.clear();
        ++line_hint;
      }
    }
  }
  if (m.triangles.empty()) throw std::runtime_error("STL file '" + path + "' holds no triangles");
  // Weld identical vertices so that closedness and shared edges are meaningful.
  std::vector<Vec3> unique;
  std::vector<int> remap(m.vertices.size());
  {
    std::vector<int> order(m.vertices.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
    std::sort(order.begin(), order.end(), [&](int a, int b) {
      const Vec3 &p = m.vertices[a], &q = m.vertices[b];
      return std::tie(p.x(), p.y(), p.z()) < std::tie(q.x(), q.y(), q.z());
    });
    for (size_t k = 0; k < order.size(); ++k) {
      if (k == 0 || m.vertices[order[k]] != m.vertices[order[k - 1]])
        unique.push_back(m.vertices[order[k]]);
      remap[order[k]] = static_cast<int>(unique.size()) - 1;
    }
  }
  for (auto& t : m.triangles) t = Eigen::Vector3i(remap[t[0]], remap[t[1]], remap[t[2]]);
  m.vertices = std::move(unique);
  // Closed when every edge is shared by exactly two triangles.
  std::vector<std::pair<int, int>> edges;
  for (const auto& t : m.triangles)
    for (int e = 0; e < 3; ++e) {
      int a = t[e], b = t[(e + 1) % 3];
      edges.emplace_back(std::min(a, b), std::max(a, b));
    }
  std::sort(edges.begin(), edges.end());
  bool closed = !edges.empty();
  for (size_t i = 0; i < edges.size();) {
    size_t j = i;
    while (j < edges.size() && edges[j] == edges[i]) ++j;
    if (j - i != 2) closed = false;
    i = j;
  }
  m.closed = closed;
  return m;
}

}  // namespace sortsim::geometry
