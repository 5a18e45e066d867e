#include "sortsim/dem/output.hpp"

#include "sortsim/core/config.hpp"
#include "sortsim/core/io.hpp"

#include <cstdio>
#include <filesystem>
#include <ostream>

namespace sortsim::dem {

void write_spheres_vtp(const World& world, const std::string& path) {
  std::vector<SphereState> sp;
  world.spheres(sp);
  std::vector<geometry::Vec3> pts(sp.size());
  vtk::Array radius{"radius", 1, {}}, cls{"class", 1, {}}, id{"particle_id", 1, {}},
      vel{"velocity", 3, {}};
  radius.values.reserve(sp.size());
  for (std::size_t k = 0; k < sp.size(); ++k) {
    pts[k] = sp[k].centre;
    radius.values.push_back(sp[k].radius);
    cls.values.push_back(sp[k].class_index);
    id.values.push_back(static_cast<double>(sp[k].particle_id));
    for (int d = 0; d < 3; ++d) vel.values.push_back(sp[k].velocity[d]);
  }
  vtk::write_points(path, pts, {radius, cls, id, vel});
}

void write_walls_vtp(const World& world, const std::string& path) {
  geometry::TriangleMesh all;
  vtk::Array part{"part", 1, {}}, moving{"moving", 1, {}};
  const auto parts = world.wall_parts();
  const auto& motions = world.settings().wall_motions;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const auto m = geometry::triangulate(parts[i].shape);
    const int base = static_cast<int>(all.vertices.size());
    all.vertices.insert(all.vertices.end(), m.vertices.begin(), m.vertices.end());
    bool moves = parts[i].motion.moving();
    for (const auto& wm : motions)
      if (wm.part == parts[i].name) moves = true;
    for (const auto& t : m.triangles) {
      all.triangles.emplace_back(t[0] + base, t[1] + base, t[2] + base);
      part.values.push_back(static_cast<double>(i));
      moving.values.push_back(moves ? 1.0 : 0.0);
    }
  }
  vtk::write_triangles(path, all, {part, moving});
}

void write_particles_csv(const World& world, const std::string& path) {
  const auto& names = world.class_names();
  const auto& hoppers = world.hopper_names();
  io::write_file_atomic(path, [&](std::ostream& out) {
    out << "id,class,mass_kg,equivalent_diameter_m,inserted_at_s,fate,hopper,fate_time_s\n";
    for (const auto& r : world.records()) {
      out << r.id << ',' << names[r.class_index] << ',' << config::format_double(r.mass) << ','
          << config::format_double(r.equivalent_diameter) << ','
          << config::format_double(r.inserted_at) << ',' << fate_name(r.fate) << ','
          << (r.hopper >= 0 ? hoppers[r.hopper] : std::string()) << ','
          << (r.fate == Fate::InFlight ? std::string() : config::format_double(r.fate_time))
          << '\n';
    }
  });
}

namespace {
const std::string& created(const std::string& folder) {
  std::filesystem::create_directories(folder);
  return folder;
}
}  // namespace

VtkSeries::VtkSeries(std::string folder)
    : folder_(created(folder)), spheres_(folder_ + "/spheres.pvd"), walls_(folder_ + "/walls.pvd") {}

void VtkSeries::write(const World& world) {
  char name[64];
  std::snprintf(name, sizeof name, "spheres_%06d.vtp", frames_);
  write_spheres_vtp(world, folder_ + "/" + name);
  spheres_.add(world.time(), name);
  if (!walls_written_ || world.walls_move()) {
    std::snprintf(name, sizeof name, "walls_%06d.vtp", frames_);
    write_walls_vtp(world, folder_ + "/" + name);
    walls_.add(world.time(), name);
    walls_written_ = true;
  }
  ++frames_;
}

std::string VtkSeries::last_spheres_file() const {
  return spheres_.entries().empty() ? std::string() : spheres_.entries().back().file;
}

std::string VtkSeries::last_walls_file() const {
  return walls_.entries().empty() ? std::string() : walls_.entries().back().file;
}

void VtkSeries::save_state(ArchiveWriter& a) const {
  a.tag("dem.vtk_series");
  a.write(frames_);
  a.write(walls_written_);
  spheres_.save_entries(a);
  walls_.save_entries(a);
}

void VtkSeries::load_state(ArchiveReader& a) {
  a.tag("dem.vtk_series");
  a.read(frames_);
  a.read(walls_written_);
  spheres_.load_entries(a);
  walls_.load_entries(a);
}

}  // namespace sortsim::dem
