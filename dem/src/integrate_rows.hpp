// Internal: the first half of a step for a block of particles at once (kick, drift, free rotation,
// angular velocity, rotation matrix), written lane by lane so that it vectorises across particles.
// Built for the baseline x86-64 (SSE2) and, as clones picked at load time, for AVX2 and AVX-512
// (GCC target_clones), with -ffp-contract=off: every lane does the scalar path's operations in its
// order (kick_drift_rotate in world_impl.hpp, Eigen's quaternion formulas written out), so every
// clone gives its bits.
// Why: at S2's load this pass was 17 % of a run, a serial chain of five sub-rotations per particle
// that one scalar particle at a time leaves the cores mostly idle on.
#pragma once

namespace sortsim::dem::detail {

inline constexpr int kRotationBlock = 8;

// Particle arrays as ParticleArrays stores them: Vec3 as 3 doubles, quaternions as x, y, z, w.
struct RotationBlockArgs {
  double* x;
  double* v;
  double* L;
  double* w;
  double* q;
  const double* f;
  const double* t;
  const double* mass;
  const double* inertia;
  double dt;
};

// Particles [first, first + kRotationBlock), none isotropic (a fixed count: GCC 12 left the loop
// scalar with a variable one). Writes their new x, v, L, q, w
// and their rotation matrices (row-major, R[9 * lane + 3 * row + col]) and returns true; or
// returns false and writes nothing when a half-angle of a sub-rotation reaches 1e-2 rad, beyond the
// series of sincos_small (the caller then takes the scalar path, which calls sin and cos).
bool kick_drift_rotate_block(const RotationBlockArgs& a, int first, double* R);

}  // namespace sortsim::dem::detail
