#include "host/octree/insert.hpp"

namespace dualmap {

InsertStats insert_points(const Exec& exec, Octree& tree, const float* xyz, size_t n) {
  const PointKeys cells = point_cells(exec, tree.grid(), xyz, n);
  InsertStats s;
  s.outside = cells.outside;
  s.invalid = cells.invalid;
  s.hits = cells.code.size();
  tree.apply_scan(cells.code, {});
  return s;
}

InsertStats insert_rays(const Exec& exec, Octree& tree, const Rays& rays, double max_range) {
  const RayKeys keys = ray_keys(exec, tree.grid(), rays, max_range);
  InsertStats s;
  s.hits = keys.occupied.size();
  s.misses = keys.free.size();
  s.outside = keys.rays_outside;  // includes every ray whose end is outside
  s.invalid = keys.invalid;
  s.crossed = keys.crossed;
  tree.apply_scan(keys.occupied, keys.free);
  return s;
}

}  // namespace dualmap
