// Ghost values of the domain boundary conditions. Ghost cells mirror the interior widths, so a
// mirrored value 2 u_b - u_in puts u_b exactly on the boundary: no-slip, moving and inlet walls are
// second order without special stencils. Axes are filled in order x, y, z over the whole padded range
// of the other axes, so edges and corners take consistent values.
#include "solver_impl.hpp"

namespace sortsim::cfd {

using detail::G;
using detail::kOpen;

namespace {
// Calls fn(index along the other two axes as offset) for the whole padded plane normal to d.
template <class Fn>
void for_plane(const detail::Layout& lay, int d, Fn fn) {
  const int e1 = (d + 1) % 3, e2 = (d + 2) % 3;
  for (int b = -G; b <= lay.n[e2] + G; ++b)
    for (int a = -G; a <= lay.n[e1] + G; ++a) fn(a * lay.s[e1] + b * lay.s[e2] + G * (lay.s[e1] + lay.s[e2]));
}
}  // namespace

void FlowSolver::Impl::fill_ghosts(VelocityField& v, int layers) const {
  for (int d = 0; d < 3; ++d) {
    const long sd = lay.s[d];
    const int n = lay.n[d];
    const auto& lo_bc = settings.boundaries[2 * d];
    const auto& hi_bc = settings.boundaries[2 * d + 1];
    for (int a = 0; a < 3; ++a) {
      auto& f = v[a];
      // Offset of index i along d: (i + G) * sd, plus the plane offset.
      auto at = [&](long plane, int i) -> double& { return f[plane + (i + G) * sd]; };
      if (periodic[d]) {
        if (a == d) {
          for_plane(lay, d, [&](long pl) {
            at(pl, n) = at(pl, 0);
            for (int m = 1; m <= layers; ++m) {
              at(pl, -m) = at(pl, n - m);
              at(pl, n + m) = at(pl, m);
            }
          });
        } else {
          for_plane(lay, d, [&](long pl) {
            for (int m = 1; m <= layers; ++m) {
              at(pl, -m) = at(pl, n - m);
              at(pl, n - 1 + m) = at(pl, m - 1);
            }
          });
        }
        continue;
      }
      if (a == d) {
        // Normal component: the boundary face holds its value (walls, inlets) or is open (outlets).
        for_plane(lay, d, [&](long pl) {
          for (int side = 0; side < 2; ++side) {
            const int b = side == 0 ? 0 : n;
            const int dir = side == 0 ? 1 : -1;  // towards the interior
            const bool open = state[a][pl + (b + G) * sd] == kOpen;
            for (int m = 1; m <= layers; ++m)
              at(pl, b - dir * m) = open ? at(pl, b) : 2.0 * at(pl, b) - at(pl, b + dir * m);
          }
        });
      } else {
        // Tangential components: the condition is fixed per side, so each layer is one plain pass
        // over the plane (per plane the writes come in the same order as per element: the same
        // values where a single cell makes a ghost read another).
        for (int side = 0; side < 2; ++side) {
          const auto& bc = side == 0 ? lo_bc : hi_bc;
          for (int m = 0; m < layers; ++m) {
            const int gi = side == 0 ? -1 - m : n + m;
            const int ii = side == 0 ? m : n - 1 - m;
            switch (bc.type) {
              case BoundaryType::Wall:
              case BoundaryType::Inlet: {
                const double twice = 2.0 * bc.velocity[a];
                for_plane(lay, d, [&](long pl) { at(pl, gi) = twice - at(pl, ii); });
                break;
              }
              case BoundaryType::Outlet:
                for_plane(lay, d, [&](long pl) {
                  const double in = at(pl, ii);
                  // Normal velocity at the boundary next to this face (mean of the two d-faces
                  // either side of it along a): air entering takes no tangential velocity with it.
                  const long fb = pl + ((side == 0 ? 0 : n) + G) * sd;
                  const long fb2 = fb - lay.s[a];
                  const double vn = fb2 >= 0 ? 0.5 * (v[d][fb] + v[d][fb2]) : v[d][fb];
                  const bool entering = side == 0 ? vn > 0.0 : vn < 0.0;
                  at(pl, gi) = entering ? -in : in;
                });
                break;
              default:  // slip and the rest: mirrored
                for_plane(lay, d, [&](long pl) { at(pl, gi) = at(pl, ii); });
                break;
            }
          }
        }
      }
    }
  }
}

void FlowSolver::Impl::fill_pressure_ghosts(std::vector<double>& q) const {
  for (int d = 0; d < 3; ++d) {
    const long sd = lay.s[d];
    const int n = lay.n[d];
    for_plane(lay, d, [&](long pl) {
      // Outlets hold p_open on the boundary (0, or the total-pressure value where air enters);
      // elsewhere the ghost is never used by a gradient.
      const double lo = p_open[pl + (-1 + G) * sd], hi = p_open[pl + (n + G) * sd];
      for (int m = 1; m <= G; ++m) {
        if (periodic[d]) {
          q[pl + (-m + G) * sd] = q[pl + (n - m + G) * sd];
          q[pl + (n - 1 + m + G) * sd] = q[pl + (m - 1 + G) * sd];
        } else {
          q[pl + (-m + G) * sd] = lo;
          q[pl + (n - 1 + m + G) * sd] = hi;
        }
      }
    });
  }
}

void FlowSolver::Impl::update_open_pressure() {
  if (!settings.outlet_total_pressure) return;
  for (int d = 0; d < 3; ++d) {
    if (periodic[d]) continue;
    const long sd = lay.s[d];
    const int n = lay.n[d];
    for (int side = 0; side < 2; ++side) {
      if (settings.boundaries[2 * d + side].type != BoundaryType::Outlet) continue;
      for_plane(lay, d, [&](long pl) {
        const long f = pl + ((side == 0 ? 0 : n) + G) * sd;  // the boundary face
        const long g = side == 0 ? pl + (-1 + G) * sd : f;   // the ghost cell beyond it
        if (state[d][f] != detail::kOpen) {
          p_open[g] = 0.0;
          return;
        }
        const double un = u[d][f];
        const bool entering = side == 0 ? un > 0.0 : un < 0.0;
        p_open[g] = entering ? -0.5 * rho * un * un : 0.0;
      });
    }
  }
}

}  // namespace sortsim::cfd
