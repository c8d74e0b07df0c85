// Kernel octree_keys: keys vs a brute-force voxelization, ray cells vs a brute-force exact
// segment/box test, outside points reported, sort + unique vs std::sort, and equality across
// back-ends and thread counts.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <vector>

#include "host/core/error.hpp"
#include "host/vk/available.hpp"
#include "kernels/octree_keys.hpp"
#include "kernels/octree_ray_walk.hpp"
#if DUALMAP_HAVE_VULKAN
#include "kernels/vulkan/kernels.hpp"
#endif

namespace dualmap {
namespace {

using octree_keys::kNoKey;

/// Brute force: the cell k (over all 2^L) whose double interval [(k-h) res, (k-h+1) res) holds x.
int brute_key(double x, double res, int depth) {
  const int half = 1 << (depth - 1);
  for (int k = 0; k < 2 * half; ++k) {
    const double lo = (k - half) * res, hi = (k - half + 1) * res;
    if (x >= lo && x < hi) return k;
  }
  return -1;
}

TEST(OctreeKeys, PointKeysMatchBruteForceVoxelization) {
  std::mt19937 rng(7);
  for (double res : {0.0625, 0.05, 0.13}) {
    const OctreeGrid grid{res, 10};
    const double half_side = grid.side() / 2;
    std::uniform_real_distribution<float> u(static_cast<float>(-half_side * 1.1),
                                            static_cast<float>(half_side * 1.1));
    std::vector<float> xyz;
    for (int i = 0; i < 3000; ++i) xyz.push_back(u(rng));
    // Exact cell boundaries and the cube's faces.
    for (int k : {-512, -511, -1, 0, 1, 511}) xyz.push_back(static_cast<float>(k * res));
    while (xyz.size() % 3) xyz.push_back(0.0f);
    const size_t n = xyz.size() / 3;
    const PointKeys keys = point_keys(Exec{Backend::Serial, 1}, grid, xyz.data(), n);
    size_t outside = 0;
    for (size_t i = 0; i < n; ++i) {
      int expect[3];
      bool in = true;
      for (int a = 0; a < 3; ++a) {
        expect[a] = brute_key(xyz[3 * i + a], res, grid.depth);
        in = in && expect[a] >= 0;
      }
      if (!in) {
        ++outside;
        EXPECT_EQ(keys.code[i], kNoKey) << "point " << i;
        continue;
      }
      ASSERT_NE(keys.code[i], kNoKey) << "point " << i;
      uint32_t got[3];
      octree_keys::morton_decode(keys.code[i], got);
      for (int a = 0; a < 3; ++a) {
        const double x = xyz[3 * i + a];
        const double frac = x / res - std::floor(x / res);
        const bool near_boundary = std::min(frac, 1.0 - frac) < 1e-9;
        // x * (1/res) (OctoMap) and the interval test may round differently only at a boundary.
        if (res == 0.0625 || !near_boundary) EXPECT_EQ(static_cast<int>(got[a]), expect[a]);
        else EXPECT_LE(std::abs(static_cast<int>(got[a]) - expect[a]), 1);
      }
    }
    EXPECT_EQ(keys.outside, outside);
    EXPECT_GT(outside, 0u);
    EXPECT_EQ(keys.invalid, 0u);
  }
}

// point_keys runs a branch-free, vectorized form of the element function point_code (and of
// its finite / outside tests): same code for every point, on every CPU back-end and thread
// count, including cube faces, cell borders, -0, denormals, huge values, NaN and infinities;
// counts equal those of a scalar loop over point_code; point_keys_into reuses its output.
TEST(OctreeKeys, PointKeysEqualElementFunction) {
  std::mt19937 rng(5);
  const float specials[] = {0.0f, -0.0f, 1e-40f, -1e-40f, 3.2767f, -3.2768f, 3.2768f,
                            -3.27681f, 1e30f, -1e30f, std::nanf(""), INFINITY, -INFINITY,
                            0.05f, -0.05f, 0.15f, -0.15f, 1.0f, -1.0f};
  for (const OctreeGrid grid : {OctreeGrid{0.05, 16}, OctreeGrid{0.0001, 16}, OctreeGrid{0.13, 3}}) {
    const float side = static_cast<float>(grid.side());
    std::uniform_real_distribution<float> u(-0.6f * side, 0.6f * side);
    std::vector<float> xyz;
    for (int i = 0; i < 70000; ++i)
      xyz.push_back(i % 7 == 0 ? specials[rng() % (sizeof specials / sizeof specials[0])] : u(rng));
    const size_t n = xyz.size() / 3;
    const octree_keys::OctreeKeyParams p = make_key_params(grid);
    size_t outside = 0, invalid = 0;
    for (size_t i = 0; i < n; ++i) {
      const float* q = &xyz[3 * i];
      if (octree_keys::point_code(p, q) != kNoKey) continue;
      if (std::isfinite(q[0]) && std::isfinite(q[1]) && std::isfinite(q[2])) ++outside;
      else ++invalid;
    }
    ASSERT_GT(outside, 0u);
    ASSERT_GT(invalid, 0u);
    PointKeys reused;
    for (const Exec e : {Exec{Backend::Serial, 1}, Exec{Backend::Tbb, 1}, Exec{Backend::Tbb, 2},
                         Exec{Backend::OpenMP, 2}}) {
      SCOPED_TRACE(std::string(backend_name(e.backend)) + " " + std::to_string(e.threads));
      const PointKeys k = point_keys(e, grid, xyz.data(), n);
      point_keys_into(e, grid, xyz.data(), n, reused);
      ASSERT_EQ(k.code.size(), n);
      for (size_t i = 0; i < n; ++i)
        ASSERT_EQ(k.code[i], octree_keys::point_code(p, &xyz[3 * i])) << "point " << i;
      EXPECT_EQ(k.outside, outside);
      EXPECT_EQ(k.invalid, invalid);
      EXPECT_EQ(reused.code, k.code);
      EXPECT_EQ(reused.outside, outside);
      EXPECT_EQ(reused.invalid, invalid);
    }
  }
}

TEST(OctreeKeys, MortonRoundTripsAndOrdersChildrenLikeOctoMap) {
  std::mt19937 rng(3);
  for (int i = 0; i < 10000; ++i) {
    const uint32_t k[3] = {static_cast<uint32_t>(rng() & 0xffff), static_cast<uint32_t>(rng() & 0xffff),
                          static_cast<uint32_t>(rng() & 0xffff)};
    uint32_t back[3];
    const uint64_t code = octree_keys::morton_encode(k);
    octree_keys::morton_decode(code, back);
    ASSERT_EQ(back[0], k[0]);
    ASSERT_EQ(back[1], k[1]);
    ASSERT_EQ(back[2], k[2]);
    const int level_bit = static_cast<int>(rng() % 16);
    const unsigned child = ((k[0] >> level_bit) & 1) | (((k[1] >> level_bit) & 1) << 1) |
                           (((k[2] >> level_bit) & 1) << 2);
    ASSERT_EQ((code >> (3 * level_bit)) & 7, child);
  }
}

TEST(OctreeKeys, ReportsOutsideAndNonFinitePoints) {
  const OctreeGrid grid{0.05, 16};
  const float nan = std::nanf("");
  const std::vector<float> xyz = {0, 0, 0, 1e6f, 0, 0, -1e6f, 5, 5, nan, 0, 0,
                                  1638.35f, -1638.0f, 0, 1638.4f, 0, 0, INFINITY, 0, 0};
  const PointKeys k = point_keys(Exec{Backend::Tbb, 2}, grid, xyz.data(), xyz.size() / 3);
  EXPECT_NE(k.code[0], kNoKey);
  EXPECT_EQ(k.code[1], kNoKey);
  EXPECT_EQ(k.code[2], kNoKey);
  EXPECT_EQ(k.code[3], kNoKey);
  EXPECT_NE(k.code[4], kNoKey);  // inside, on the lower face
  EXPECT_EQ(k.code[5], kNoKey);  // the upper face belongs to no cell
  EXPECT_EQ(k.outside, 3u);
  EXPECT_EQ(k.invalid, 2u);
  EXPECT_THROW(make_key_params(OctreeGrid{0.0, 16}), Error);
  EXPECT_THROW(make_key_params(OctreeGrid{0.05, 17}), Error);
}

/// Length of segment a->b inside the box [lo, lo+res)^3 (slab method, double).
double inside_length(const double a[3], const double b[3], const double lo[3], double res) {
  double t0 = 0, t1 = 1;
  for (int i = 0; i < 3; ++i) {
    const double d = b[i] - a[i];
    if (d == 0) {
      if (a[i] < lo[i] || a[i] >= lo[i] + res) return -1;  // half-open cells
      continue;
    }
    double ta = (lo[i] - a[i]) / d, tb = (lo[i] + res - a[i]) / d;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  if (t1 < t0) return -1;
  const double len = std::sqrt((b[0] - a[0]) * (b[0] - a[0]) + (b[1] - a[1]) * (b[1] - a[1]) +
                               (b[2] - a[2]) * (b[2] - a[2]));
  return (t1 - t0) * len;
}

/// Random rays plus rays along axes, diagonals through cell corners, and degenerate ones.
std::vector<float> test_rays(std::mt19937& rng, double res, std::vector<float>& origins) {
  std::uniform_real_distribution<float> u(-3.0f, 3.0f);
  std::vector<float> ends;
  auto add = [&](float ox, float oy, float oz, float ex, float ey, float ez) {
    origins.insert(origins.end(), {ox, oy, oz});
    ends.insert(ends.end(), {ex, ey, ez});
  };
  for (int i = 0; i < 400; ++i) add(u(rng), u(rng), u(rng), u(rng), u(rng), u(rng));
  const float r = static_cast<float>(res);
  for (int axis = 0; axis < 3; ++axis)
    for (float sign : {1.0f, -1.0f}) {
      float e[3] = {0.013f, 0.021f, -0.017f};
      e[axis] += sign * 2.0f;
      add(0.013f, 0.021f, -0.017f, e[0], e[1], e[2]);
      float f[3] = {0, 0, 0};  // along a cell face / edge
      f[axis] = sign * 2.0f;
      add(0, 0, 0, f[0], f[1], f[2]);
    }
  add(0, 0, 0, 20 * r, 20 * r, 20 * r);        // through cell corners
  add(r, 2 * r, 0, 13 * r, 14 * r, 12 * r);    // corner to corner, shifted
  add(0.5f * r, 0.5f * r, 0.5f * r, -9.5f * r, 10.5f * r, 0.5f * r);  // 2D diagonal
  add(0.01f, 0.01f, 0.01f, 0.02f, 0.02f, 0.02f);                       // same cell
  return ends;
}

TEST(OctreeKeys, RayCellsMatchBruteForceSegmentBoxTest) {
  std::mt19937 rng(11);
  const double res = 0.0625;
  const OctreeGrid grid{res, 8};
  const auto p = make_key_params(grid);
  std::vector<float> origins;
  const std::vector<float> ends = test_rays(rng, res, origins);
  const size_t n = ends.size() / 3;
  for (size_t r = 0; r < n; ++r) {
    const float* o = &origins[3 * r];
    const float* e = &ends[3 * r];
    bool outside = false;
    std::vector<uint64_t> cells(octree_keys::segment_cells(p, o, e, nullptr, 0, &outside));
    octree_keys::segment_cells(p, o, e, cells.data(), static_cast<uint32_t>(cells.size()),
                               &outside);
    ASSERT_FALSE(outside);
    const double a[3] = {o[0], o[1], o[2]}, b[3] = {e[0], e[1], e[2]};
    uint32_t ko[3], ke[3];
    ASSERT_TRUE(octree_keys::point_to_key(p, o, ko));
    ASSERT_TRUE(octree_keys::point_to_key(p, e, ke));
    const uint64_t end_code = octree_keys::morton_encode(ke);
    std::set<uint64_t> got(cells.begin(), cells.end());
    ASSERT_EQ(got.size(), cells.size()) << "ray " << r << " has duplicates";
    EXPECT_EQ(got.count(end_code), 0u) << "the end cell is not free";
    if (!cells.empty()) {
      EXPECT_EQ(cells.front(), octree_keys::morton_encode(ko));
    }
    // 6-connected walk.
    for (size_t i = 1; i < cells.size(); ++i) {
      uint32_t u[3], v[3];
      octree_keys::morton_decode(cells[i - 1], u);
      octree_keys::morton_decode(cells[i], v);
      int dist = 0;
      for (int k = 0; k < 3; ++k) dist += std::abs(static_cast<int>(u[k]) - static_cast<int>(v[k]));
      ASSERT_EQ(dist, 1) << "ray " << r << " step " << i;
    }
    // Brute force over the bounding box of the segment.
    uint32_t lo[3], hi[3];
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(ko[k], ke[k]) - (std::min(ko[k], ke[k]) > 0 ? 1 : 0);
      hi[k] = std::max(ko[k], ke[k]) + 1;
    }
    for (uint32_t x = lo[0]; x <= hi[0]; ++x)
      for (uint32_t y = lo[1]; y <= hi[1]; ++y)
        for (uint32_t z = lo[2]; z <= hi[2]; ++z) {
          const uint32_t key[3] = {x, y, z};
          const double corner[3] = {(static_cast<double>(x) - p.half_size) * res,
                                    (static_cast<double>(y) - p.half_size) * res,
                                    (static_cast<double>(z) - p.half_size) * res};
          const double len = inside_length(a, b, corner, res);
          const uint64_t code = octree_keys::morton_encode(key);
          if (code == end_code) continue;
          if (got.count(code)) {
            EXPECT_GE(len, -1e-9) << "ray " << r << ": a free cell the segment misses";
          } else {
            EXPECT_LT(len, 1e-6 * res) << "ray " << r << ": a crossed cell is not free ("
                                       << x << "," << y << "," << z << ")";
          }
        }
  }
}

TEST(OctreeKeys, SortUniqueMatchesStdSort) {
  std::mt19937_64 rng(5);
  for (size_t n : {size_t{0}, size_t{1}, size_t{100}, size_t{5000}, size_t{300000}}) {
    std::vector<uint64_t> v(n);
    for (auto& x : v) x = (rng() % 5000) * 0x9e3779b97f4a7c15ull >> (rng() % 2 ? 20 : 0);
    std::vector<uint64_t> expect = v;
    std::sort(expect.begin(), expect.end());
    expect.erase(std::unique(expect.begin(), expect.end()), expect.end());
    for (Backend b : {Backend::Serial, Backend::Tbb, Backend::OpenMP}) {
      std::vector<uint64_t> got = v;
      sort_unique(Exec{b, 2}, got);
      ASSERT_EQ(got, expect) << backend_name(b) << " n=" << n;
    }
  }
}

TEST(OctreeKeys, MaxRangeCutsRaysAndDropsTheirHit) {
  const OctreeGrid grid{0.1, 16};
  const std::vector<float> ends = {5.05f, 0.03f, 0.03f, 1.05f, 0.03f, 0.03f};
  Rays rays;
  rays.ends = ends.data();
  rays.count = 2;
  const RayKeys k = ray_keys(Exec{Backend::Serial, 1}, grid, rays, 2.0);
  ASSERT_EQ(k.occupied.size(), 1u);  // only the short ray hits
  uint32_t key[3];
  octree_keys::morton_decode(k.occupied[0], key);
  EXPECT_EQ(key[0], 32768u + 10);
  // The long ray is cut at 2 m (x = 1.9999..., cell 19, excluded as an end cell): it carves
  // x cells 0..18, of which cell 10 is the short ray's hit (occupied wins): 18 free cells.
  EXPECT_EQ(k.free.size(), 18u);
  octree_keys::morton_decode(k.free.back(), key);
  EXPECT_EQ(key[0], 32768u + 18);
}

TEST(OctreeKeys, RayWalkVisitsTheCellsOfSegmentCells) {
  std::mt19937 rng(23);
  for (int depth : {8, 16}) {
    const auto p = make_key_params(OctreeGrid{0.0625, depth}, 2.5);
    std::vector<float> origins;
    const std::vector<float> ends = test_rays(rng, 0.0625, origins);
    for (size_t r = 0; r < ends.size() / 3; ++r) {
      const float* o = &origins[3 * r];
      const float* e = &ends[3 * r];
      const auto ref = octree_keys::ray_cells(p, o, e, nullptr, 0);
      std::vector<uint64_t> expect(ref.free_count);
      octree_keys::ray_cells(p, o, e, expect.data(), ref.free_count);
      const auto s = octree_keys::ray_segment(p, o, e);
      EXPECT_EQ(s.occupied, ref.occupied);
      EXPECT_EQ(s.ray_outside, ref.ray_outside);
      std::vector<uint64_t> got;
      if (s.walk)
        octree_keys::walk_segment(p, o, s, [&](int32_t x, int32_t y, int32_t z) {
          const uint32_t k[3] = {static_cast<uint32_t>(x), static_cast<uint32_t>(y),
                                 static_cast<uint32_t>(z)};
          got.push_back(octree_keys::morton_encode(k));
        });
      ASSERT_EQ(got, expect) << "depth " << depth << " ray " << r;
    }
  }
}

TEST(OctreeKeys, BitmapRayKeysEqualSortedRayKeys) {
  std::mt19937 rng(29);
  std::vector<float> origins;
  std::vector<float> ends = test_rays(rng, 0.05, origins);
  std::uniform_real_distribution<float> far(-40.0f, 40.0f);
  for (int i = 0; i < 3000; ++i) {  // a scan from one origin, some beyond the range
    origins.insert(origins.end(), {0.31f, -0.2f, 1.1f});
    ends.insert(ends.end(), {far(rng), far(rng), far(rng) * 0.1f});
  }
  ends[0] = std::nanf("");  // an invalid ray
  ends[4] = 9e3f;           // an end outside the cube (depth 16, 5 cm: +-1638 m)
  Rays rays;
  rays.ends = ends.data();
  rays.origins = origins.data();
  rays.count = ends.size() / 3;
  for (double range : {-1.0, 15.0}) {
    const OctreeGrid grid{0.05, 16};
    const RayKeys ref = ray_keys_sorted(Exec{Backend::Serial, 1}, grid, rays, range);
    ASSERT_GT(ref.free.size(), 10000u);
    for (const Exec& exec : {Exec{Backend::Serial, 1}, Exec{Backend::Tbb, 2},
                             Exec{Backend::OpenMP, 2}})
      for (uint64_t max_cells : {kRayBitmapMaxCells, uint64_t{4096}}) {  // 16^3: most overflow
        const RayKeys got = ray_keys_bitmap(exec, grid, rays, range, max_cells);
        EXPECT_EQ(got.free, ref.free) << backend_name(exec.backend) << " range " << range;
        EXPECT_EQ(got.occupied, ref.occupied);
        EXPECT_EQ(got.crossed, ref.crossed);
        EXPECT_EQ(got.rays_outside, ref.rays_outside);
        EXPECT_EQ(got.ends_outside, ref.ends_outside);
        EXPECT_EQ(got.invalid, ref.invalid);
      }
  }
}

TEST(OctreeKeys, PointCellsAreTheSortedUniquePointKeys) {
  std::mt19937 rng(31);
  std::uniform_real_distribution<float> u(-4.0f, 4.0f);
  std::vector<float> xyz;
  for (int i = 0; i < 30000; ++i) {  // clustered: many points per cell
    const float c[3] = {u(rng), u(rng), u(rng) * 0.2f};
    for (int j = 0; j < 3; ++j) xyz.insert(xyz.end(), {c[0] + 0.01f * j, c[1], c[2]});
  }
  xyz.insert(xyz.end(), {std::nanf(""), 0.0f, 0.0f, 5e4f, 0.0f, 0.0f, -0.0f, -1e-9f, 0.05f});
  const size_t n = xyz.size() / 3;
  const OctreeGrid grid{0.05, 16};
  PointKeys expect = point_keys(Exec{Backend::Serial, 1}, grid, xyz.data(), n);
  std::sort(expect.code.begin(), expect.code.end());
  expect.code.erase(std::unique(expect.code.begin(), expect.code.end()), expect.code.end());
  ASSERT_EQ(expect.code.back(), kNoKey);
  expect.code.pop_back();
  for (const Exec& exec : {Exec{Backend::Serial, 1}, Exec{Backend::Tbb, 2},
                           Exec{Backend::OpenMP, 2}})
    for (uint64_t max_cells : {kPointBitmapMaxCells, uint64_t{4096}}) {  // all in, most out
      const PointKeys got = point_cells(exec, grid, xyz.data(), n, max_cells);
      EXPECT_EQ(got.code, expect.code) << backend_name(exec.backend) << " " << max_cells;
      EXPECT_EQ(got.outside, 1u);
      EXPECT_EQ(got.invalid, 1u);
    }
}

// ---- identical across back-ends and thread counts --------------------------------------------

struct BackendCase {
  Backend backend;
  int threads;
};

class OctreeKeysBackends : public ::testing::TestWithParam<BackendCase> {
 protected:
  void SetUp() override {
    if (GetParam().backend == Backend::Vulkan && !vulkan_available())
      GTEST_SKIP() << vulkan_unavailable_reason();
  }
};

TEST_P(OctreeKeysBackends, SameAsSerial) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<float> u(-2.0f, 2.0f);
  std::vector<float> xyz(3 * 20000);
  for (auto& v : xyz) v = u(rng);
  xyz[3] = 1e7f;  // one outside: cut by the range, no hit
  xyz[6] = 0.1f;
  xyz[7] = 2e4f;  // and one outside within the range (ends_outside)
  const OctreeGrid grid{0.05, 16};
  const Exec serial{Backend::Serial, 1};
  const Exec exec{GetParam().backend, GetParam().threads};
  const PointKeys a = point_keys(serial, grid, xyz.data(), xyz.size() / 3);
  const PointKeys b = point_keys(exec, grid, xyz.data(), xyz.size() / 3);
  EXPECT_EQ(a.code, b.code);
  EXPECT_EQ(a.outside, b.outside);
  Rays rays;
  rays.ends = xyz.data();
  rays.count = xyz.size() / 3;
  rays.origin[0] = 0.3f;
  const RayKeys ra = ray_keys(serial, grid, rays, 3e4);
  const RayKeys rb = ray_keys(exec, grid, rays, 3e4);
  EXPECT_EQ(ra.free, rb.free);
  EXPECT_EQ(ra.occupied, rb.occupied);
  EXPECT_EQ(ra.crossed, rb.crossed);
  EXPECT_EQ(ra.rays_outside, rb.rays_outside);
  EXPECT_EQ(ra.ends_outside, 1u);
  std::vector<uint64_t> oa, ob;
  EXPECT_EQ(ray_cells_compacted(serial, grid, rays, 5.0, &oa),
            ray_cells_compacted(exec, grid, rays, 5.0, &ob));
  EXPECT_EQ(oa, ob);
#if DUALMAP_HAVE_VULKAN
  if (exec.backend == Backend::Vulkan) {  // the write pass in chunks of at most 1000 cells
    vulkan::g_ray_chunk_cells = 1000;
    const RayKeys rc = ray_keys(exec, grid, rays, 3e4);
    std::vector<uint64_t> oc;
    const std::vector<uint64_t> cc = ray_cells_compacted(exec, grid, rays, 5.0, &oc);
    vulkan::g_ray_chunk_cells = 0;
    EXPECT_EQ(rc.free, ra.free);
    EXPECT_EQ(rc.occupied, ra.occupied);
    EXPECT_EQ(cc, ray_cells_compacted(serial, grid, rays, 5.0, nullptr));
    EXPECT_EQ(oc, oa);
  }
#endif
}

INSTANTIATE_TEST_SUITE_P(All, OctreeKeysBackends,
                         ::testing::Values(BackendCase{Backend::Serial, 1},
                                           BackendCase{Backend::Tbb, 1}, BackendCase{Backend::Tbb, 2},
                                           BackendCase{Backend::OpenMP, 1},
                                           BackendCase{Backend::OpenMP, 2},
                                           BackendCase{Backend::Vulkan, 1}),
                         [](const auto& info) {
                           return std::string(backend_name(info.param.backend)) +
                                  std::to_string(info.param.threads);
                         });

}  // namespace
}  // namespace dualmap
