// The vectorized ray walk into a byte map (kernels/octree_ray_walk_simd.hpp) against the scalar
// walk_segment, cell for cell: maps covering the rays, maps covering a part of them (the rest
// spilled), rays of every kind (random, axis-aligned, along faces, through corners, one cell,
// a direction component that underflows to zero), odd counts and skipped rays; and ray_keys on
// a dense room scan (the byte-map path) against ray_keys_sorted on every back-end.
#include <gtest/gtest.h>

#include <random>
#include <set>
#include <tuple>
#include <vector>

#include "kernels/cell_bitmap.hpp"
#include "kernels/octree_keys.hpp"
#include "kernels/octree_ray_walk_simd.hpp"
#include "tests/octree_room.hpp"

namespace dualmap {
namespace {

using Cell = std::tuple<int32_t, int32_t, int32_t>;

struct TestRays {
  std::vector<float> origins, ends;
  void add(float ox, float oy, float oz, float ex, float ey, float ez) {
    origins.insert(origins.end(), {ox, oy, oz});
    ends.insert(ends.end(), {ex, ey, ez});
  }
  size_t count() const { return ends.size() / 3; }
};

TestRays mixed_rays(std::mt19937& rng, float r) {
  TestRays t;
  std::uniform_real_distribution<float> u(-3.0f, 3.0f);
  for (int i = 0; i < 601; ++i) t.add(u(rng), u(rng), u(rng), u(rng), u(rng), u(rng));
  for (int axis = 0; axis < 3; ++axis)
    for (float sign : {1.0f, -1.0f}) {
      float e[3] = {0.013f, 0.021f, -0.017f};
      e[axis] += sign * 2.0f;
      t.add(0.013f, 0.021f, -0.017f, e[0], e[1], e[2]);  // axis-aligned
      float f[3] = {0, 0, 0};
      f[axis] = sign * 2.0f;
      t.add(0, 0, 0, f[0], f[1], f[2]);  // along a cell face / edge
    }
  t.add(0, 0, 0, 20 * r, 20 * r, 20 * r);                                  // cell corners
  t.add(0.5f * r, 0.5f * r, 0.5f * r, -9.5f * r, 10.5f * r, 0.5f * r);       // 2D diagonal
  t.add(0.01f, 0.01f, 0.01f, 0.02f, 0.02f, 0.02f);                           // one cell
  t.add(-1.4e-45f, 0.3f, 0.2f, 0.0f, 2.3f, 0.2f);  // x keys differ, x direction underflows to 0
  t.add(0.1f, 0.1f, 0.1f, std::nanf(""), 0.0f, 0.0f);                        // not walked
  return t;
}

struct Walked {
  std::set<Cell> cells;
  uint64_t count = 0;
};

Walked reference(const octree_keys::OctreeKeyParams& p, const TestRays& t,
                 const std::vector<octree_keys::RaySegment>& seg) {
  Walked w;
  for (size_t i = 0; i < seg.size(); ++i)
    if (seg[i].walk)
      w.count += octree_keys::walk_segment(p, &t.origins[3 * i], seg[i],
                                           [&](int32_t x, int32_t y, int32_t z) {
                                             w.cells.insert({x, y, z});
                                           });
  return w;
}

template <bool Shared>
Walked vector_walk(const octree_keys::OctreeKeyParams& p, const TestRays& t,
                   const std::vector<octree_keys::RaySegment>& seg, const cell_bitmap::KeyBox& box,
                   int lanes) {
  const cell_bitmap::Bitmap layout(box);
  cell_bitmap::ByteMap map(layout);
  const auto view = octree_keys::ByteMapView::of(map, p);
  Walked w;
  std::set<Cell> spilled;
  auto spill = [&](int32_t x, int32_t y, int32_t z) {
    EXPECT_LT(view.index(x, y, z), 0) << "a cell inside the map was spilled";
    spilled.insert({x, y, z});
  };
  w.count = octree_keys::walk_segments_bytes<Shared>(
      p, seg.data(), 0, seg.size(), [&](size_t i) { return &t.origins[3 * i]; }, view, spill,
      lanes);
  for (uint32_t z = 0; z < map.extent(2); ++z)
    for (uint32_t y = 0; y < map.extent(1); ++y)
      for (uint32_t x = 0; x < map.extent(0); ++x)
        if (map.data()[x * map.stride(0) + y * map.stride(1) + z * map.stride(2)])
          w.cells.insert({static_cast<int32_t>(x + map.lo(0)), static_cast<int32_t>(y + map.lo(1)),
                          static_cast<int32_t>(z + map.lo(2))});
  w.cells.insert(spilled.begin(), spilled.end());
  return w;
}

TEST(OctreeRayWalk, VectorWalkMarksTheCellsOfWalkSegment) {
  std::mt19937 rng(37);
  for (int depth : {8, 16}) {
    const float r = 0.0625f;
    const auto p = make_key_params(OctreeGrid{r, depth}, 2.5);
    const TestRays t = mixed_rays(rng, r);
    std::vector<octree_keys::RaySegment> seg(t.count());
    cell_bitmap::KeyBox all;
    for (size_t i = 0; i < t.count(); ++i) {
      seg[i] = octree_keys::ray_segment(p, &t.origins[3 * i], &t.ends[3 * i]);
      if (!seg[i].walk) continue;
      all.add(seg[i].key_origin);
      all.add(seg[i].key_end);
    }
    const Walked ref = reference(p, t, seg);
    ASSERT_GT(ref.count, 10000u);
    // The whole box; a box around the centre holding about half the cells of a ray; a thin
    // slab (most cells spilled).
    cell_bitmap::KeyBox full = all, centre = all, slab = all;
    full.pad(1, 2u * p.half_size);
    const uint32_t half = p.half_size;
    for (int a = 0; a < 3; ++a) {
      centre.lo[a] = half - 12;
      centre.hi[a] = half + 12;
    }
    slab.lo[2] = half - 2;
    slab.hi[2] = half + 3;
    // Every width: 4 lanes (AVX2, when the CPU has it), 2 (SSE2), 1 (scalar).
    for (int lanes : {4, 2, 1}) {
      for (const auto& box : {full, centre, slab}) {
        const Walked plain = vector_walk<false>(p, t, seg, box, lanes);
        EXPECT_EQ(plain.count, ref.count) << "depth " << depth << " lanes " << lanes;
        EXPECT_EQ(plain.cells, ref.cells) << "depth " << depth << " lanes " << lanes;
        const Walked shared = vector_walk<true>(p, t, seg, box, lanes);
        EXPECT_EQ(shared.count, ref.count);
        EXPECT_EQ(shared.cells, ref.cells);
      }
      // Ray counts below, at and above the lane count: the lane bookkeeping at the end.
      for (size_t n : {size_t{1}, size_t{2}, size_t{3}, size_t{5}, size_t{64}, size_t{65}}) {
        const std::vector<octree_keys::RaySegment> part(seg.begin(), seg.begin() + n);
        const Walked got = vector_walk<false>(p, t, part, full, lanes), want = reference(p, t, part);
        EXPECT_EQ(got.cells, want.cells) << n << " rays, lanes " << lanes;
        EXPECT_EQ(got.count, want.count) << n << " rays, lanes " << lanes;
      }
    }
  }
}

TEST(OctreeRayWalk, RoomScanRayKeysEqualSortedRayKeysOnEveryBackend) {
  const double origin[3] = {0.2, -0.3, 1.1};
  const std::vector<float> xyz = test::room_scan(61, 121, origin);
  Rays rays;
  rays.ends = xyz.data();
  rays.count = xyz.size() / 3;
  for (int a = 0; a < 3; ++a) rays.origin[a] = static_cast<float>(origin[a]);
  const OctreeGrid grid{0.05, 16};
  const RayKeys ref = ray_keys_sorted(Exec{Backend::Serial, 1}, grid, rays, 8.0);
  ASSERT_GT(ref.free.size(), 100000u);
  for (const Exec& exec : {Exec{Backend::Serial, 1}, Exec{Backend::Tbb, 1}, Exec{Backend::Tbb, 2},
                           Exec{Backend::OpenMP, 2}}) {
    const RayKeys got = ray_keys_bitmap(exec, grid, rays, 8.0);
    EXPECT_EQ(got.free, ref.free) << backend_name(exec.backend) << " " << exec.threads;
    EXPECT_EQ(got.occupied, ref.occupied);
    EXPECT_EQ(got.crossed, ref.crossed);
  }
}

}  // namespace
}  // namespace dualmap
