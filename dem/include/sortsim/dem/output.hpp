// Output of the DEM: ParaView-readable VTK series of the spheres and the walls, and the particle
// records (particles.csv). Files are written atomically (core/io, core/vtk_output).
#pragma once

#include "sortsim/core/archive.hpp"
#include "sortsim/core/vtk_output.hpp"
#include "sortsim/dem/world.hpp"

#include <string>

namespace sortsim::dem {

// Spheres as a point cloud (.vtp): point data radius, class, particle_id, velocity.
void write_spheres_vtp(const World& world, const std::string& path);
// Walls as triangles (.vtp): cell data part (index into World::wall_parts()) and moving (0/1).
void write_walls_vtp(const World& world, const std::string& path);
// One line per particle ever inserted:
//   id,class,mass_kg,equivalent_diameter_m,inserted_at_s,fate,hopper,fate_time_s
// (fate: in_flight, absorbed, lost; hopper: its name or empty; fate_time empty while in flight).
void write_particles_csv(const World& world, const std::string& path);

// Frames into a folder: spheres_NNNNNN.vtp listed in spheres.pvd, the walls once in walls.pvd
// (every frame when walls move). Restartable: its state goes into checkpoints.
class VtkSeries {
 public:
  VtkSeries() = default;
  explicit VtkSeries(std::string folder);
  void write(const World& world);
  int frames() const { return frames_; }
  // The files of the last frame, relative to the folder (the walls: the last ones written).
  std::string last_spheres_file() const;
  std::string last_walls_file() const;
  void save_state(ArchiveWriter& out) const;
  void load_state(ArchiveReader& in);

 private:
  std::string folder_;
  vtk::Series spheres_, walls_;
  int frames_ = 0;
  bool walls_written_ = false;
};

}  // namespace sortsim::dem
