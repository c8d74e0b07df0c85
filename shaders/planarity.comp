#version 450
// Kernel "planarity": Cupec's criteria (2) and (3) per vertex. GLSL twin of
// kernels/planarity_element.hpp (plane_signed_distance, plane_pass_bits, plane_accepts,
// own_plane_pass_at, label_by_adjacent_planes_at, classify_planar_at), line by line.
// The mode (DUALMAP_PLANARITY_*: push.mode, also the pipeline's DUALMAP_VARIANT, which main()
// branches on) picks the entry point. The uint8_t outputs (pass bits, classes) and Mesh::nbr
// are bytes packed 4 per uint (byte k of word i = vertex 4i+k): one invocation per 4
// vertices; labels are one int per vertex.
#extension GL_GOOGLE_include_directive : require
#include "shared.h"

layout(local_size_x = DUALMAP_WORKGROUP_SIZE) in;
layout(std430, binding = 0) readonly buffer Xyz { float xyz[]; };
layout(std430, binding = 1) readonly buffer Normal { float normals[]; };  // 3 per vertex
layout(std430, binding = 2) readonly buffer Label { int label[]; };
layout(std430, binding = 3) readonly buffer Planes { float planes[]; };   // 4 per segment
layout(std430, binding = 4) readonly buffer Nbr { uint nbr_words[]; };
layout(std430, binding = 5) writeonly buffer OutBytes { uint out_words[]; };
layout(std430, binding = 6) writeonly buffer OutLabel { int out_label[]; };
layout(push_constant) uniform Push { PlanarityPushGpu push; };

#include "glsl_compat.glsl"

vec3 load_point(uint i) { return vec3(xyz[3u * i], xyz[3u * i + 1u], xyz[3u * i + 2u]); }
vec3 load_normal(uint i) {
  return vec3(normals[3u * i], normals[3u * i + 1u], normals[3u * i + 2u]);
}
uint nbr_at(uint i) { return (nbr_words[i >> 2u] >> ((i & 3u) * 8u)) & 0xffu; }

float plane_signed_distance(uint k, vec3 p) {
  const uint b = 4u * (k - 1u);
  const vec3 n = vec3(planes[b], planes[b + 1u], planes[b + 2u]);
  precise float d = dot3(n, p) - planes[b + 3u];
  return d;
}

uint plane_pass_bits(uint k, vec3 p, vec3 n) {
  const uint b = 4u * (k - 1u);
  const vec3 nj = vec3(planes[b], planes[b + 1u], planes[b + 2u]);
  uint bits = 0u;
  if (abs(plane_signed_distance(k, p)) <= push.p.sigma_p) bits |= DUALMAP_PLANE_PASS_DISTANCE;
  // finite1: a NaN normal fails (3) here as in C++, whatever a driver assumes of NaN.
  precise float dn = length3(n - nj);
  if (all_finite(n) && dn <= push.p.sigma_n) bits |= DUALMAP_PLANE_PASS_NORMAL;
  return bits;
}

bool plane_accepts(uint bits) {
  const uint need = push.p.use_normal != 0u
                        ? (DUALMAP_PLANE_PASS_DISTANCE | DUALMAP_PLANE_PASS_NORMAL)
                        : DUALMAP_PLANE_PASS_DISTANCE;
  return (bits & need) == need;
}

uint own_plane_pass_at(uint i) {
  const vec3 p = load_point(i);
  const int k = label[i];
  if (k <= 0 || !all_finite(p)) return 0u;
  return plane_pass_bits(uint(k), p, load_normal(i));
}

int label_by_adjacent_planes_at(uint r, uint c) {
  const int dr[6] = int[6](0, 1, 1, 0, -1, -1);
  const int dc[6] = int[6](1, 1, 0, -1, -1, 0);
  const uint i = r * push.p.cols + c;
  const vec3 p = load_point(i);
  if (!all_finite(p)) return 0;
  const vec3 n = load_normal(i);
  const uint bits_nbr = nbr_at(i);
  int best = 0;
  float best_dist = 0.0;
  for (int k = -1; k < 6; ++k) {  // k = -1: the vertex itself
    int cand = label[i];
    if (k >= 0) {
      if ((bits_nbr & (1u << uint(k))) == 0u) continue;
      cand = label[uint(int(r) + dr[k]) * push.p.cols + uint(int(c) + dc[k])];
    }
    if (cand <= 0 || cand == best) continue;
    if (!plane_accepts(plane_pass_bits(uint(cand), p, n))) continue;
    const float dist = abs(plane_signed_distance(uint(cand), p));
    if (best == 0 || dist < best_dist || (dist == best_dist && cand < best)) {
      best = cand;
      best_dist = dist;
    }
  }
  return best;
}

uint classify_planar_at(uint i) {
  if (!all_finite(load_point(i))) return DUALMAP_CLASS_NO_RETURN;
  if (label[i] <= 0) return DUALMAP_CLASS_NON_PLANAR;
  return plane_accepts(own_plane_pass_at(i)) ? DUALMAP_CLASS_PLANAR : DUALMAP_CLASS_NON_PLANAR;
}

void main() {
  const uint item = DUALMAP_ITEM_INDEX();
  const uint n = push.p.rows * push.p.cols;
  if (DUALMAP_VARIANT == DUALMAP_PLANARITY_RELABEL) {  // = push.mode
    if (item >= n) return;
    out_label[item] = label_by_adjacent_planes_at(item / push.p.cols, item % push.p.cols);
    return;
  }
  if (4u * item >= n) return;
  uint packed = 0u;
  for (uint k = 0u; k < 4u; ++k) {
    const uint i = 4u * item + k;
    if (i >= n) break;
    const uint v = DUALMAP_VARIANT == DUALMAP_PLANARITY_OWN_PASS ? own_plane_pass_at(i)
                                                           : classify_planar_at(i);
    packed |= v << (8u * k);
  }
  out_words[item] = packed;
}
