#include "integrate_rows.hpp"

#include <algorithm>
#include <cmath>

namespace sortsim::dem::detail {

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__)
#define SORTSIM_ROTATION_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define SORTSIM_ROTATION_CLONES
#endif

namespace {

constexpr double k2 = 1.0 / 2.0, k6 = 1.0 / 6.0, k12 = 1.0 / 12.0, k20 = 1.0 / 20.0, k30 = 1.0 / 30.0,
                 k42 = 1.0 / 42.0;

// rotate_about (world_impl.hpp) for axis k (a = k + 1, b = k + 2 mod 3), with its early return
// and the series of sincos_small as selects; `biggest` keeps the largest half-angle (the series
// holds below 1e-2 rad).
#define SORTSIM_ROTATE(K, A, B, HH)                                                         \
  {                                                                                         \
    const double phi = (HH) * lb[K] / in[K];                                                \
    const double hx = 0.5 * phi;                                                            \
    biggest = std::max(biggest, std::fabs(hx));                                                       \
    const double x2 = hx * hx;                                                              \
    const double sh = hx * (1.0 - x2 * k6 * (1.0 - x2 * k20 * (1.0 - x2 * k42)));           \
    const double ch = 1.0 - x2 * k2 * (1.0 - x2 * k12 * (1.0 - x2 * k30));                  \
    const double s = 2.0 * sh * ch, c = (ch - sh) * (ch + sh);                              \
    const double la = lb[A], lbb = lb[B];                                                   \
    const double w0 = qw, va = qv[A], vb = qv[B], vk = qv[K];                               \
    const bool turn = phi != 0.0;                                                           \
    lb[A] = turn ? c * la + s * lbb : la;                                                   \
    lb[B] = turn ? -s * la + c * lbb : lbb;                                                 \
    qw = turn ? ch * w0 - sh * vk : w0;                                                     \
    qv[K] = turn ? ch * vk + sh * w0 : vk;                                                  \
    qv[A] = turn ? ch * va + sh * vb : va;                                                  \
    qv[B] = turn ? ch * vb - sh * va : vb;                                                  \
  }

}  // namespace

SORTSIM_ROTATION_CLONES
bool kick_drift_rotate_block(const RotationBlockArgs& a, int first, double* __restrict R) {
  constexpr int W = kRotationBlock;
  // Lanes in and out of structure-of-arrays copies: the lane loop then reads and writes contiguous
  // rows only (with the particles' interleaved arrays in it GCC 12 kept it scalar).
  double ix[3][W], iv[3][W], iL[3][W], iq[4][W], iF[3][W], iT[3][W], iI[3][W], im[W];
  double ox[3][W], ov[3][W], oL[3][W], oq[4][W], ow[3][W], oR[9][W];
  const double dt = a.dt, h = 0.5 * dt;
  {
    const long p3 = 3 * static_cast<long>(first), p4 = 4 * static_cast<long>(first);
    for (int l = 0; l < W; ++l) {
      for (int d = 0; d < 3; ++d) {
        ix[d][l] = a.x[p3 + 3 * l + d];
        iv[d][l] = a.v[p3 + 3 * l + d];
        iL[d][l] = a.L[p3 + 3 * l + d];
        iF[d][l] = a.f[p3 + 3 * l + d];
        iT[d][l] = a.t[p3 + 3 * l + d];
        iI[d][l] = a.inertia[p3 + 3 * l + d];
      }
      for (int d = 0; d < 4; ++d) iq[d][l] = a.q[p4 + 4 * l + d];
      im[l] = a.mass[first + l];
    }
  }
  double biggest = 0.0;
#pragma omp simd reduction(max : biggest)
  for (int l = 0; l < W; ++l) {
    // Kick and drift: p.v += (h / m) f; p.L += h t; p.x += dt v.
    const double hm = h / im[l];
    const double vel[3] = {iv[0][l] + hm * iF[0][l], iv[1][l] + hm * iF[1][l], iv[2][l] + hm * iF[2][l]};
    const double am[3] = {iL[0][l] + h * iT[0][l], iL[1][l] + h * iT[1][l], iL[2][l] + h * iT[2][l]};
    for (int d = 0; d < 3; ++d) {
      ox[d][l] = ix[d][l] + dt * vel[d];
      ov[d][l] = vel[d];
      oL[d][l] = am[d];
    }
    const double in[3] = {iI[0][l], iI[1][l], iI[2][l]};
    double qv[3] = {iq[0][l], iq[1][l], iq[2][l]};
    double qw = iq[3][l];
    // Lb = q.conjugate() * L (Eigen's _transformVector: uv = u x v, uv += uv, v + w uv + u x uv).
    double lb[3];
    {
      const double u0 = -qv[0], u1 = -qv[1], u2 = -qv[2];
      double uv0 = u1 * am[2] - u2 * am[1], uv1 = u2 * am[0] - u0 * am[2], uv2 = u0 * am[1] - u1 * am[0];
      uv0 += uv0, uv1 += uv1, uv2 += uv2;
      lb[0] = am[0] + qw * uv0 + (u1 * uv2 - u2 * uv1);
      lb[1] = am[1] + qw * uv1 + (u2 * uv0 - u0 * uv2);
      lb[2] = am[2] + qw * uv2 + (u0 * uv1 - u1 * uv0);
    }
    SORTSIM_ROTATE(2, 0, 1, h)
    SORTSIM_ROTATE(1, 2, 0, h)
    SORTSIM_ROTATE(0, 1, 2, dt)
    SORTSIM_ROTATE(1, 2, 0, h)
    SORTSIM_ROTATE(2, 0, 1, h)
    // q.normalize(): Eigen sums the squares of (x, y, z, w) as two pairs, (x^2 + z^2) + (y^2 + w^2).
    {
      const double z = (qv[0] * qv[0] + qv[2] * qv[2]) + (qv[1] * qv[1] + qw * qw);
      const double norm = std::sqrt(z);
      const bool scale = z > 0.0;
      qv[0] = scale ? qv[0] / norm : qv[0];
      qv[1] = scale ? qv[1] / norm : qv[1];
      qv[2] = scale ? qv[2] / norm : qv[2];
      qw = scale ? qw / norm : qw;
    }
    // w = q * (Lb / I).
    {
      const double b0 = lb[0] / in[0], b1 = lb[1] / in[1], b2 = lb[2] / in[2];
      double uv0 = qv[1] * b2 - qv[2] * b1, uv1 = qv[2] * b0 - qv[0] * b2, uv2 = qv[0] * b1 - qv[1] * b0;
      uv0 += uv0, uv1 += uv1, uv2 += uv2;
      ow[0][l] = b0 + qw * uv0 + (qv[1] * uv2 - qv[2] * uv1);
      ow[1][l] = b1 + qw * uv1 + (qv[2] * uv0 - qv[0] * uv2);
      ow[2][l] = b2 + qw * uv2 + (qv[0] * uv1 - qv[1] * uv0);
    }
    oq[0][l] = qv[0], oq[1][l] = qv[1], oq[2][l] = qv[2], oq[3][l] = qw;
    // Eigen's toRotationMatrix.
    {
      const double tx = 2.0 * qv[0], ty = 2.0 * qv[1], tz = 2.0 * qv[2];
      const double twx = tx * qw, twy = ty * qw, twz = tz * qw;
      const double txx = tx * qv[0], txy = ty * qv[0], txz = tz * qv[0];
      const double tyy = ty * qv[1], tyz = tz * qv[1], tzz = tz * qv[2];
      oR[0][l] = 1.0 - (tyy + tzz);
      oR[1][l] = txy - twz;
      oR[2][l] = txz + twy;
      oR[3][l] = txy + twz;
      oR[4][l] = 1.0 - (txx + tzz);
      oR[5][l] = tyz - twx;
      oR[6][l] = txz - twy;
      oR[7][l] = tyz + twx;
      oR[8][l] = 1.0 - (txx + tyy);
    }
  }
  if (!(biggest < 1e-2)) return false;
  double* __restrict xo = a.x + 3 * static_cast<long>(first);
  double* __restrict vo = a.v + 3 * static_cast<long>(first);
  double* __restrict Lo = a.L + 3 * static_cast<long>(first);
  double* __restrict wo = a.w + 3 * static_cast<long>(first);
  double* __restrict qo = a.q + 4 * static_cast<long>(first);
  for (int l = 0; l < W; ++l) {
    for (int d = 0; d < 3; ++d) {
      xo[3 * l + d] = ox[d][l];
      vo[3 * l + d] = ov[d][l];
      Lo[3 * l + d] = oL[d][l];
      wo[3 * l + d] = ow[d][l];
    }
    for (int d = 0; d < 4; ++d) qo[4 * l + d] = oq[d][l];
    for (int k = 0; k < 9; ++k) R[9 * l + k] = oR[k][l];
  }
  return true;
}

}  // namespace sortsim::dem::detail
