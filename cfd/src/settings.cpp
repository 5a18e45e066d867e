// The `air:` section of a scenario. Every key is read here, with its unit, meaning and range.
#include "sortsim/cfd/settings.hpp"

#include "solver_impl.hpp"

#include <cmath>

namespace sortsim::cfd {

using config::Doc;
using config::Range;

const char* boundary_type_name(BoundaryType t) {
  switch (t) {
    case BoundaryType::Wall: return "wall";
    case BoundaryType::Slip: return "slip";
    case BoundaryType::Inlet: return "inlet";
    case BoundaryType::Outlet: return "outlet";
    case BoundaryType::Periodic: return "periodic";
  }
  return "?";
}

std::vector<std::string> convection_scheme_names() { return AdvectionRegistry::names(); }

namespace {
const char* kFaceNames[6] = {"x_min", "x_max", "y_min", "y_max", "z_min", "z_max"};

AxisSpec read_stretching(config::Section s, const char* axis_name) {
  AxisSpec a;
  const std::string type =
      s.choice("type", "uniform", {"uniform", "tanh", "focus"},
               {"", "Cell distribution along this axis: uniform; tanh clusters cells at both ends "
                    "(walls); focus clusters them around `focus`."});
  a.stretching = type == "tanh" ? Stretching::Tanh : type == "focus" ? Stretching::Focus : Stretching::Uniform;
  a.strength = s.get("strength", 1.5,
                     {"", "Clustering strength beta of the mapping; the end-to-centre width ratio is "
                          "about cosh(beta)^2 for tanh.",
                      Range::between(0.0, 10.0)});
  a.focus = s.get("focus", 0.0, {"m", "Coordinate the cells cluster around (type focus).", Range::any()});
  (void)axis_name;
  return a;
}
}  // namespace

Settings read_settings(config::Section root) {
  Settings st;
  auto air = root.section("air", "The air solver (incompressible Navier-Stokes, cfd/).");

  auto dom = air.section("domain", "Box of the air domain (SI, machine frame).", true);
  st.domain_min = dom.require_vector3("min", {"m", "Lower corner of the air domain."});
  st.domain_max = dom.require_vector3("max", {"m", "Upper corner of the air domain."});
  for (int d = 0; d < 3; ++d)
    dom.check(st.domain_max[d] > st.domain_min[d], "max",
              std::string("max > min on every axis (") + "xyz"[d] + ")",
              config::format_double(st.domain_max[d]) + " <= " + config::format_double(st.domain_min[d]));

  auto g = air.section("grid", "Cells of the air domain.");
  const double cell_size = g.get("cell_size", 0.004,
                                 {"m", "Cell width used on every axis when `cells` is not given (4 mm: "
                                       "the coupled nozzle box of ~0.15 x 0.2 x 0.12 m then has ~56k cells).",
                                  Range::positive()});
  const std::vector<double> cells =
      g.get("cells", std::vector<double>{},
            {"", "Cells per axis [nx, ny, nz]; overrides cell_size. One cell across an axis makes the "
                 "flow two-dimensional there. Empty (the default, as a resolved scenario writes it): "
                 "from cell_size."});
  const bool has_cells = !cells.empty();
  auto stretch = g.section("stretching", "Per-axis cell clustering (x, y, z); default uniform.");
  const char* axis_names[3] = {"x", "y", "z"};
  for (int d = 0; d < 3; ++d) {
    st.axes[d] = read_stretching(stretch.section(axis_names[d], "Stretching of this axis."), axis_names[d]);
    const double L = st.domain_max[d] - st.domain_min[d];
    int n = 1;
    if (has_cells) {
      g.check(cells.size() == 3, "cells", "three cell counts [nx, ny, nz]",
              std::to_string(cells.size()) + " values");
      if (cells.size() == 3) {
        const double c = cells[d];
        g.check(c >= 1 && c == std::floor(c) && c <= 1 << 14, "cells", "whole numbers >= 1",
                config::format_double(c));
        n = static_cast<int>(c);
      }
    } else if (L > 0.0) {
      n = std::max(1, static_cast<int>(std::lround(L / cell_size)));
    }
    st.axes[d].cells = n;
  }
  if (!air.documenting()) {
    const long total = static_cast<long>(st.axes[0].cells) * st.axes[1].cells * st.axes[2].cells;
    g.check(total <= 50'000'000L, has_cells ? "cells" : "cell_size", "at most 5e7 cells",
            std::to_string(total) + " cells");
  }

  st.density = air.get("density", 1.204, {"kg/m^3", "Air density (20 C, 1 atm).", Range::positive()});
  st.viscosity = air.get("viscosity", 1.81e-5, {"Pa s", "Dynamic viscosity of air (20 C).", Range::non_negative()});
  st.convection = air.choice(
      "convection", "tvd_van_leer", AdvectionRegistry::names(),
      {"", "Convection scheme: tvd_* (bounded, explicit, Courant number <= 1; van Leer, minmod, "
           "superbee, MC limiters), upwind, or semi_lagrangian / semi_lagrangian_maccormack (stable at any "
           "Courant number; the MacCormack variant is second order)."});
  const std::string diffusion =
      air.choice("diffusion", "explicit", {"explicit", "implicit", "legendre"},
                 {"", "Viscous term: explicit (time step limited to about h^2 / (6 nu)), implicit (backward "
                      "Euler, a multigrid solve per component; no viscous limit, for fine grids at low Reynolds "
                      "numbers) or legendre (explicit in s stages, RKL1 super-time-stepping of Meyer, Balsara & "
                      "Aslam 2012: no viscous limit, s grows as the square root of the step over the viscous "
                      "limit; cheaper than implicit where that ratio is below ~100)."});
  st.diffusion = diffusion == "implicit" ? Diffusion::Implicit
                 : diffusion == "legendre" ? Diffusion::Legendre : Diffusion::Explicit;

  auto ts = air.section("time_step", "Time-step control of the air solver.");
  const std::string control =
      ts.choice("control", "adaptive", {"adaptive", "fixed"},
                {"", "adaptive: from the Courant and viscous limits each step; fixed: `fixed`, refused when "
                     "above the stability limit."});
  st.time.adaptive = control == "adaptive";
  st.time.fixed_dt = ts.get("fixed", 1e-4, {"s", "The time step when control is fixed.", Range::positive()});
  st.time.fixed_dt_location = ts.location_of("fixed");
  st.time.fixed_dt_key = ts.key_path("fixed");
  st.time.cfl = ts.get("cfl", 0.0,
                       {"", "Target Courant number of the adaptive step (0: the scheme's default, 0.5 for "
                            "tvd_*, 2 for semi-Lagrangian). Refused above 1 for the explicit schemes.",
                        Range::non_negative()});
  st.time.viscous_number = ts.get("viscous_number", 0.8,
                                  {"", "Fraction of the explicit-diffusion stability limit the adaptive step uses.",
                                   Range{0.0, 1.0, true, false}});
  st.time.max_dt = ts.get("max", 1e-3, {"s", "Largest adaptive time step.", Range::positive()});
  st.time.advection_cfl = ts.get(
      "advection_cfl", 0.0,
      {"", "Largest Courant number of one convection sub-step (0: no sub-steps). A step above it convects "
           "in ceil(Courant / advection_cfl) sub-steps, with the inlet patches' sources in each, and "
           "projects the pressure once: the cost of a step stays near that of one, while the jets keep the "
           "resolution in time of the sub-step (semi-Lagrangian convection loses a jet's core when a step "
           "carries it past its own source).",
       Range::non_negative()});
  st.time.local_substeps = ts.get(
      "local_substeps", false,
      {"", "Convection sub-steps only where they matter: cells whose Courant number over the step exceeds "
           "advection_cfl, the reach of the blowing inlet patches in the step, and ceil(advection_cfl) + 1 "
           "cells around them; the rest of the domain convects once over the whole step (its Courant "
           "number is below advection_cfl there). The plain semi_lagrangian scheme only (the others "
           "sub-step everywhere); not on a domain with a periodic axis. false: sub-steps everywhere."});
  if (!air.documenting() && AdvectionRegistry::contains(st.convection)) {
    const auto scheme = AdvectionRegistry::create(st.convection);
    ts.check(st.time.cfl <= scheme->cfl_limit(), "cfl",
             "a Courant number <= " + config::format_double(scheme->cfl_limit()) + " (stability limit of " +
                 st.convection + ")",
             config::format_double(st.time.cfl));
  }

  auto ps = air.section("pressure", "Pressure Poisson solver.");
  st.pressure.method = ps.choice("solver", "mgpcg", {"mgpcg", "multigrid"},
                                 {"", "mgpcg: conjugate gradients preconditioned by a multigrid V-cycle; "
                                      "multigrid: V-cycles alone."});
  st.pressure.tolerance =
      ps.get("tolerance", 5e-9,
             {"", "Stop when the largest cell divergence after the projection, |div u| h / U_ref, is below "
                  "this (U_ref: the largest air speed).",
              Range{0.0, 1e-2, true, false}});
  st.pressure.max_iterations =
      ps.get("max_iterations", 200, {"", "Iteration limit of the pressure solve per step.", Range::at_least(1)});
  st.pressure.smoothing_sweeps = ps.get(
      "smoothing_sweeps", 2, {"", "Red-black Gauss-Seidel sweeps before and after each coarse-grid correction.",
                              Range::between(1, 8)});

  st.outlet_total_pressure =
      air.choice("open_boundary_inflow", "static_pressure", {"static_pressure", "total_pressure"},
                 {"", "Where air enters through an outlet face: static_pressure holds p = 0 there (air "
                      "is drawn in freely; a through-flow between open faces is not damped); "
                      "total_pressure holds p + rho u^2 / 2 = 0, so that entrained air starts from rest "
                      "(OpenFOAM's totalPressure / pressureInletOutletVelocity; use it for a box open on "
                      "all sides around jets)."}) == "total_pressure";
  auto bs = air.section("boundaries", "Boundary condition of each domain face.");
  for (int f = 0; f < 6; ++f) {
    auto b = bs.section(kFaceNames[f], "One face of the air domain.");
    const std::string type =
        b.choice("type", "outlet", {"wall", "slip", "inlet", "outlet", "periodic"},
                 {"", "wall: no-slip (moving with `velocity`); slip: symmetry plane; inlet: air enters with "
                      "`velocity`; outlet: open at pressure 0 (air may leave or be entrained); periodic: "
                      "both faces of the axis."});
    auto& fb = st.boundaries[f];
    fb.type = type == "wall" ? BoundaryType::Wall
              : type == "slip" ? BoundaryType::Slip
              : type == "inlet" ? BoundaryType::Inlet
              : type == "periodic" ? BoundaryType::Periodic
                                   : BoundaryType::Outlet;
    fb.velocity = b.get("velocity", Vec3(Vec3::Zero()),
                        {"m/s", "Wall velocity (tangential: a moving wall or lid) or inlet velocity."});
    const int axis = f / 2;
    if (fb.type == BoundaryType::Wall)
      b.check(std::fabs(fb.velocity[axis]) <= 1e-12 * (1.0 + fb.velocity.norm()), "velocity",
              "a wall velocity tangential to the face (its normal component 0)",
              config::format_double(fb.velocity[axis]) + " m/s normal to it");
  }
  for (int d = 0; d < 3; ++d) {
    const bool lo = st.boundaries[2 * d].type == BoundaryType::Periodic;
    const bool hi = st.boundaries[2 * d + 1].type == BoundaryType::Periodic;
    bs.check(lo == hi, kFaceNames[2 * d + (lo ? 1 : 0)], "periodic as well (periodic axes need both faces)",
             boundary_type_name(st.boundaries[2 * d + (lo ? 1 : 0)].type));
    if (lo && st.axes[d].cells > 1)
      bs.check(st.axes[d].cells % 2 == 0, kFaceNames[2 * d], "an even number of cells along a periodic axis",
               std::to_string(st.axes[d].cells) + " cells");
    if (lo && st.time.local_substeps)
      ts.check(false, "local_substeps", "false on a domain with a periodic axis (the sub-step region does not wrap "
               "across one)", std::string("true with ") + "xyz"[d] + " periodic");
  }

  st.initial_velocity =
      air.get("initial_velocity", Vec3(Vec3::Zero()), {"m/s", "Air velocity at the start (then projected)."});

  for (auto& in : air.list("inlets", "Velocity inlet patches (nozzle exits) given in the scenario; the "
                                     "coupling adds the nozzle array itself.")) {
    InletPatchSpec p;
    p.name = in.require_string("name", {"", "Name of the patch (unique)."});
    p.centre = in.require_vector3("centre", {"m", "Centre of the exit disk."});
    p.direction = in.get("direction", Vec3(Vec3::UnitX()), {"", "Direction the air leaves in (normalised)."});
    p.diameter = in.require_double("diameter", {"m", "Exit diameter.", Range::positive()});
    p.velocity = in.get("velocity", 0.0, {"m/s", "Exit velocity at the start.", Range::any()});
    in.check(p.direction.norm() > 0.0, "direction", "a non-zero direction", "[0, 0, 0]");
    st.inlets.push_back(p);
  }

  auto out = air.section("output", "What the air solver writes.");
  st.output.interval = out.get("interval", 0.0,
                               {"s", "Simulated time between VTK snapshots (air.pvd); 0: none.", Range::non_negative()});
  st.output.log_every_steps =
      out.get("log_every_steps", 1, {"", "Write a line of air_log.csv every this many steps.", Range::at_least(1)});
  return st;
}

}  // namespace sortsim::cfd
