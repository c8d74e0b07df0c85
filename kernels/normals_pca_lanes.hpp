#pragma once
// Internal to the PCA row loop (kernels/normals_pca_rows.cpp, kernels/normals_pca_rows_avx512.cpp):
// the window moments and the eigen-solve of one vertex row in lanes of consecutive columns,
// written once for any lane count. V gives the lane types and the one operation GCC's vector
// extensions lack:
//   V::kLanes; V::F (float lanes), V::I (int32 lanes, comparison masks); V::sqrt (correctly
//   rounded, as std::sqrt).
// Every arithmetic operation is element-wise IEEE (add, sub, mul, div, sqrt correctly rounded at
// any width; no FMA: -ffp-contract=off), in the element function's order, so each lane gives the
// bits of gpu::normal_at at any width (test NormalsPcaRows.*).
//
// Everything here has internal linkage (an unnamed namespace in each including file): the
// AVX-512 file compiles it for AVX-512 only, and no copy of it may be shared with the default
// build by the linker.
#include <cmath>
#include <cstdint>
#include <cstring>

#include "kernels/normals_pca_rows.hpp"

namespace dualmap::detail {
namespace {

template <class F>
inline F lanes_splat(float v) {
  return F{} + v;
}
template <class F>
inline F lanes_load(const float* p) {
  F v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
template <class F, class I>
inline F lanes_abs(F a) {
  return (F)((I)a & 0x7fffffff);
}
template <class F>
inline F lanes_max(F a, F b) {
  return a > b ? a : b;  // max_of, lane by lane
}

template <class V>
struct PcaEigenLanes {
  typename V::F nx, ny, nz, e0, e1, e2;
  typename V::I ok;
};

/// gpu::pca_eigen (with sym3_eigenvalues and sym3_eigenvector) for kLanes windows at once: the
/// same IEEE operations in the same order, each early return a lane mask, each branch a select.
template <class V>
inline PcaEigenLanes<V> pca_eigen_lanes(typename V::F sx, typename V::F sy, typename V::F sz,
                                        typename V::F a00, typename V::F a01, typename V::F a02,
                                        typename V::F a11, typename V::F a12, typename V::F a22,
                                        typename V::F count) {
  using F = typename V::F;
  using I = typename V::I;
  const F one = lanes_splat<F>(1.0f), zero = lanes_splat<F>(0.0f);
  const F inv = one / count;
  const F mx = sx * inv, my = sy * inv, mz = sz * inv;
  a00 = a00 - mx * sx;
  a01 = a01 - mx * sy;
  a02 = a02 - mx * sz;
  a11 = a11 - my * sy;
  a12 = a12 - my * sz;
  a22 = a22 - mz * sz;
  const F big = lanes_max(
      lanes_max(lanes_max(lanes_abs<F, I>(a00), lanes_abs<F, I>(a11)),
                lanes_max(lanes_abs<F, I>(a22), lanes_abs<F, I>(a01))),
      lanes_max(lanes_abs<F, I>(a02), lanes_abs<F, I>(a12)));
  I ok = (big > zero) & (big < lanes_splat<F>(3.0e38f));
  const F sc = one / big;
  a00 = a00 * sc;
  a01 = a01 * sc;
  a02 = a02 * sc;
  a11 = a11 * sc;
  a12 = a12 * sc;
  a22 = a22 * sc;
  // sym3_eigenvalues
  const F q = (a00 + a11 + a22) / lanes_splat<F>(3.0f);
  const F b00 = a00 - q, b11 = a11 - q, b22 = a22 - q;
  const F off = a01 * a01 + a02 * a02 + a12 * a12;
  const F p2 = b00 * b00 + b11 * b11 + b22 * b22 + lanes_splat<F>(2.0f) * off;
  const I spread = p2 > zero;
  const F p = V::sqrt(p2 / lanes_splat<F>(6.0f));
  const F det = b00 * (b11 * b22 - a12 * a12) - a01 * (a01 * b22 - a12 * a02) +
                a02 * (a01 * a12 - b11 * a02);
  F r = det / (lanes_splat<F>(2.0f) * p * p * p);
  r = r < -one ? -one : (r > one ? one : r);
  // acos_accurate: its three branches as selects (for r < -0.5, 1 - |r| is 1 + r exactly).
  const F half = lanes_splat<F>(0.5f), two = lanes_splat<F>(2.0f);
  const F root = V::sqrt(half * (one - lanes_abs<F, I>(r)));
  const F arg = ((r < -half) | (r > half)) ? root : r;
  const F az = arg * arg;
  const F asin = ((((lanes_splat<F>(4.2163199048e-2f) * az + lanes_splat<F>(2.4181311049e-2f)) * az +
                    lanes_splat<F>(4.5470025998e-2f)) * az + lanes_splat<F>(7.4953002686e-2f)) * az +
                  lanes_splat<F>(1.6666752422e-1f)) * az * arg + arg;
  const F acos = r < -half ? lanes_splat<F>(3.14159265358979f) - two * asin
                           : (r > half ? two * asin : lanes_splat<F>(1.5707963267948966f) - asin);
  const F phi = acos / lanes_splat<F>(3.0f);
  // cos_sin_third(phi)
  const F z = phi * phi;
  const F c = ((((lanes_splat<F>(-2.7557319224e-7f) * z + lanes_splat<F>(2.4801587302e-5f)) * z -
                 lanes_splat<F>(1.3888888889e-3f)) * z + lanes_splat<F>(4.1666666667e-2f)) * z -
               half) * z + one;
  const F sn = (((((lanes_splat<F>(-2.5052108385e-8f) * z + lanes_splat<F>(2.7557319224e-6f)) * z -
                   lanes_splat<F>(1.9841269841e-4f)) * z + lanes_splat<F>(8.3333333333e-3f)) * z -
                 lanes_splat<F>(1.6666666667e-1f)) * z) * phi + phi;
  const F l_max = q + two * p * c;
  const F l_min = q + two * p * (-half * c - lanes_splat<F>(0.8660254037844386f) * sn);
  const F l_mid = lanes_splat<F>(3.0f) * q - l_max - l_min;
  const F mid_lo = l_mid > l_min ? l_mid : l_min;
  PcaEigenLanes<V> out;
  out.e0 = spread ? l_min : q;
  out.e1 = spread ? (mid_lo < l_max ? mid_lo : l_max) : q;
  out.e2 = spread ? l_max : q;
  ok &= out.e1 > lanes_splat<F>(1.0e-5f) * out.e2;
  // sym3_eigenvector(m, e0)
  const F lam = out.e0;
  const F r0x = a00 - lam, r0y = a01, r0z = a02;
  const F r1x = a01, r1y = a11 - lam, r1z = a12;
  const F r2x = a02, r2y = a12, r2z = a22 - lam;
  const F c01x = r0y * r1z - r0z * r1y, c01y = r0z * r1x - r0x * r1z, c01z = r0x * r1y - r0y * r1x;
  const F c02x = r0y * r2z - r0z * r2y, c02y = r0z * r2x - r0x * r2z, c02z = r0x * r2y - r0y * r2x;
  const F c12x = r1y * r2z - r1z * r2y, c12y = r1z * r2x - r1x * r2z, c12z = r1x * r2y - r1y * r2x;
  const F d01 = c01x * c01x + c01y * c01y + c01z * c01z;
  const F d02 = c02x * c02x + c02y * c02y + c02z * c02z;
  const F d12 = c12x * c12x + c12y * c12y + c12z * c12z;
  F bx = c01x, by = c01y, bz = c01z, db = d01;
  I t = d02 > db;
  bx = t ? c02x : bx;
  by = t ? c02y : by;
  bz = t ? c02z : bz;
  db = t ? d02 : db;
  t = d12 > db;
  bx = t ? c12x : bx;
  by = t ? c12y : by;
  bz = t ? c12z : bz;
  db = t ? d12 : db;
  const I has = db > zero;
  const F inv_len = one / V::sqrt(db);
  out.nx = has ? bx * inv_len : zero;
  out.ny = has ? by * inv_len : zero;
  out.nz = has ? bz * inv_len : zero;
  ok &= (out.nx * out.nx + out.ny * out.ny + out.nz * out.nz) > zero;
  out.ok = ok;
  return out;
}

/// normal_pca for every vertex of one row, kLanes consecutive columns at a time: the window
/// sums of each lane over its reached cells in row-major order (an unreached cell adds +0,
/// bit-identical to skipping it: the sums start at +0 and never become -0), then pca_eigen in
/// lanes and pca_finish in lanes.
template <class V>
inline void pca_lane_row(const PcaLaneRow& a) {
  using F = typename V::F;
  using I = typename V::I;
  constexpr int L = V::kLanes;
  const int w = a.window, half = a.half;
  const size_t rs = a.rstride;
  const uint32_t full = (1u << w) - 1u;
  const F zero = lanes_splat<F>(0.0f);
  const F ox = lanes_splat<F>(a.prm.origin_x), oy = lanes_splat<F>(a.prm.origin_y),
          oz = lanes_splat<F>(a.prm.origin_z);
  const I min_points = I{} + static_cast<int32_t>(a.prm.min_points < 0x7fffffffu
                                                      ? a.prm.min_points : 0x7fffffffu);
  for (int c = 0; c < a.cols; c += L) {
    // Lane k's window: fully connected (fast bit: all w x w cells), or its reach words.
    const int pos = 64 + c, wi = pos >> 6, off = pos & 63;
    uint64_t fast_bits = a.fast[wi] >> off;
    if (off != 0) fast_bits |= a.fast[wi + 1] << (64 - off);
    const bool all_full = (fast_bits & ((uint64_t(1) << L) - 1u)) == (uint64_t(1) << L) - 1u;
    I count_i;
    for (int k = 0; k < L; ++k)
      count_i[k] = fast_bits >> k & 1u ? w * w
                                       : static_cast<int32_t>(a.reach[(c + k) * rs + rs - 1]);
    const size_t o0 = static_cast<size_t>(a.lrow) * a.stride + a.pad + c;
    const F px = lanes_load<F>(a.x + o0), py = lanes_load<F>(a.y + o0),
            pz = lanes_load<F>(a.z + o0);
    F sx = zero, sy = zero, sz = zero;
    F m00 = zero, m01 = zero, m02 = zero, m11 = zero, m12 = zero, m22 = zero;
    // One window point's offsets into the sums and second moments (normal_pca's order).
    const auto add = [&](const F& dx, const F& dy, const F& dz) {
      sx = sx + dx;
      sy = sy + dy;
      sz = sz + dz;
      m00 = m00 + dx * dx;
      m01 = m01 + dx * dy;
      m02 = m02 + dx * dz;
      m11 = m11 + dy * dy;
      m12 = m12 + dy * dz;
      m22 = m22 + dz * dz;
    };
    if (all_full) {
      for (int lr = 0; lr < w; ++lr) {
        const size_t o = static_cast<size_t>(a.lrow + lr - half) * a.stride + a.pad + c - half;
        for (int lc = 0; lc < w; ++lc)
          add(lanes_load<F>(a.x + o + lc) - px, lanes_load<F>(a.y + o + lc) - py,
              lanes_load<F>(a.z + o + lc) - pz);
      }
    } else {
      for (int lr = 0; lr < w; ++lr) {
        I words_lr;
        int32_t any = 0;
        for (int k = 0; k < L; ++k) {
          words_lr[k] =
              static_cast<int32_t>(fast_bits >> k & 1u ? full : a.reach[(c + k) * rs + lr]);
          any |= words_lr[k];
        }
        if (any == 0) continue;
        const size_t o = static_cast<size_t>(a.lrow + lr - half) * a.stride + a.pad + c - half;
        for (int lc = 0; lc < w; ++lc) {
          const I in = ((words_lr >> lc) & 1) != 0;
          const F dx = in ? lanes_load<F>(a.x + o + lc) - px : zero;
          const F dy = in ? lanes_load<F>(a.y + o + lc) - py : zero;
          const F dz = in ? lanes_load<F>(a.z + o + lc) - pz : zero;
          add(dx, dy, dz);
        }
      }
    }
    F count_f;
    for (int k = 0; k < L; ++k) count_f[k] = static_cast<float>(count_i[k]);
    const PcaEigenLanes<V> e = pca_eigen_lanes<V>(sx, sy, sz, m00, m01, m02, m11, m12, m22, count_f);
    // pca_finish in lanes: orient_toward (dot(n, origin - p) < 0 flips n), planarity
    // l0 / (l0 + l1 + l2) with l0 = max_of(e0, 0); NaN where normal_at gives NaN (invalid
    // centre: count 0; fewer than min_points cells; pca_eigen false).
    const F toward = (e.nx * (ox - px) + e.ny * (oy - py)) + e.nz * (oz - pz);
    const I flip = toward < zero;
    const F l0 = lanes_max(e.e0, zero);
    const F pl = l0 / (l0 + e.e1 + e.e2);
    const I good = (count_i >= min_points) & (count_i > 0) & e.ok;
    const F nan = lanes_splat<F>(gpu::nan_value());
    const F nx = good ? (flip ? -e.nx : e.nx) : nan, ny = good ? (flip ? -e.ny : e.ny) : nan,
            nz = good ? (flip ? -e.nz : e.nz) : nan, plo = good ? pl : nan;
    for (int k = 0; k < L && c + k < a.cols; ++k) {
      const size_t i = a.row_i + c + k;
      a.planarity[i] = plo[k];
      gpu::store_point(a.normal, static_cast<gpu::uint>(i), gpu::vec3{nx[k], ny[k], nz[k]});
    }
  }
}

}  // namespace
}  // namespace dualmap::detail
