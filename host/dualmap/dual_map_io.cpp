#include "host/dualmap/dual_map_io.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "host/core/atomic_file.hpp"
#include "host/io/png.hpp"
#include "host/octree/bt_writer.hpp"
#include "host/sim/ray_scene.hpp"

namespace dualmap {

void plane_colour(int id, uint8_t rgb[3]) {
  // Golden-angle hues at full saturation, value alternating for neighbours.
  const double h = std::fmod(id * 137.508, 360.0) / 60.0;
  const double v = (id % 2) ? 0.95 : 0.75, s = 0.65;
  const double c = v * s, x = c * (1 - std::abs(std::fmod(h, 2.0) - 1)), m = v - c;
  double r = 0, g = 0, b = 0;
  switch (static_cast<int>(h)) {
    case 0: r = c; g = x; break;
    case 1: r = x; g = c; break;
    case 2: g = c; b = x; break;
    case 3: g = x; b = c; break;
    case 4: r = x; b = c; break;
    default: r = c; b = x; break;
  }
  rgb[0] = static_cast<uint8_t>(std::lround((r + m) * 255));
  rgb[1] = static_cast<uint8_t>(std::lround((g + m) * 255));
  rgb[2] = static_cast<uint8_t>(std::lround((b + m) * 255));
}

PlyMesh planes_mesh(const DualMap& map) {
  PlyMesh mesh;
  mesh.vertices = map.plane_triangles();
  const auto& ids = map.plane_triangle_ids();
  for (size_t t = 0; t < ids.size(); ++t) {
    uint8_t rgb[3];
    plane_colour(ids[t], rgb);
    for (int k = 0; k < 3; ++k) {
      mesh.colours.insert(mesh.colours.end(), rgb, rgb + 3);
      mesh.faces.push_back(static_cast<uint32_t>(3 * t + k));
    }
    mesh.face_segment.push_back(ids[t]);
  }
  return mesh;
}

PlyMesh voxels_mesh(const DualMap& map) {
  static const int kCubeTris[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4},
                                       {1, 5, 4}, {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6},
                                       {1, 3, 5}, {3, 7, 5}};
  const Octree& tree = map.octree();
  const double res = tree.grid().resolution;
  const double half = std::ldexp(1.0, tree.depth() - 1);
  PlyMesh mesh;
  tree.for_each_leaf([&](uint64_t code, uint32_t leaf) {
    if (!tree.occupied(leaf)) return;
    bool has_points = false;
    tree.for_each_payload(leaf, [&](bool seg, uint32_t) { has_points = has_points || !seg; });
    if (!has_points) return;
    uint32_t key[3];
    octree_keys::morton_decode(code, key);
    const uint32_t base = static_cast<uint32_t>(mesh.vertex_count());
    for (int c = 0; c < 8; ++c)
      for (int a = 0; a < 3; ++a) {
        const double lo = (static_cast<double>(key[a]) - half) * res;
        mesh.vertices.push_back(static_cast<float>(lo + (((c >> a) & 1) ? res : 0.0)));
        mesh.colours.push_back(160);
      }
    for (const auto& t : kCubeTris)
      for (int k = 0; k < 3; ++k) mesh.faces.push_back(base + static_cast<uint32_t>(t[k]));
  });
  return mesh;
}

std::string map_json(const DualMap& map) {
  using nlohmann::json;
  const Octree& tree = map.octree();
  const double res = tree.grid().resolution;
  const double half = std::ldexp(1.0, tree.depth() - 1);
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  size_t occupied = 0, voxels = 0;
  tree.for_each_leaf([&](uint64_t code, uint32_t leaf) {
    uint32_t key[3];
    octree_keys::morton_decode(code, key);
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], (key[a] - half) * res);
      hi[a] = std::max(hi[a], (key[a] - half + 1) * res);
    }
    if (!tree.occupied(leaf)) return;
    ++occupied;
    bool pts = false;
    tree.for_each_payload(leaf, [&](bool seg, uint32_t) { pts = pts || !seg; });
    voxels += pts;
  });
  json j;
  j["resolution"] = res;
  j["depth"] = tree.depth();
  j["cube_side"] = tree.grid().side();
  j["bounds"] = tree.leaf_count() ? json{{"min", {lo[0], lo[1], lo[2]}}, {"max", {hi[0], hi[1], hi[2]}}}
                                  : json(nullptr);
  j["counts"] = {{"scans", map.scan_count()},
                 {"planes", map.planes().size()},
                 {"plane_triangles", map.plane_triangle_ids().size()},
                 {"nonplanar_points", map.nonplanar_points().size() / 3},
                 {"leaves", tree.leaf_count()},
                 {"occupied_leaves", occupied},
                 {"free_leaves", tree.leaf_count() - occupied},
                 {"voxels", voxels},
                 {"inner_nodes", tree.inner_node_count()},
                 {"octree_bytes", tree.memory_bytes()}};
  j["free_space"] = map.options().free_space;
  json planes = json::array();
  for (const MapPlane& p : map.planes()) {
    json poly = json::array();
    for (const auto& v : p.polygon) poly.push_back({v.x(), v.y(), v.z()});
    planes.push_back({{"id", p.id},
                      {"normal", {p.plane.n.x(), p.plane.n.y(), p.plane.n.z()}},
                      {"d", p.plane.d},
                      {"points", p.moments.count},
                      {"polygon", poly},
                      {"scans", p.scans}});
  }
  j["planes"] = planes;
  return j.dump(2) + "\n";
}

RenderView choose_render_view(const std::vector<float>& xyz,
                              const std::vector<Eigen::Vector3d>& sensors) {
  RenderView v;
  const size_t n = xyz.size() / 3;
  if (n == 0) return v;
  // The box of the central 90% of the geometry on each axis: a scan is densest near its
  // sensor, so this frames where the content is, not the few far returns.
  Eigen::Vector3d lo, hi, full_lo, full_hi;
  std::vector<float> axis(n);
  for (int a = 0; a < 3; ++a) {
    for (size_t i = 0; i < n; ++i) axis[i] = xyz[3 * i + a];
    const auto [min_it, max_it] = std::minmax_element(axis.begin(), axis.end());
    full_lo[a] = *min_it;
    full_hi[a] = *max_it;
    const size_t k_lo = n / 20, k_hi = n - 1 - n / 20;
    std::nth_element(axis.begin(), axis.begin() + k_lo, axis.end());
    lo[a] = axis[k_lo];
    std::nth_element(axis.begin(), axis.begin() + k_hi, axis.end());
    hi[a] = axis[k_hi];
  }
  v.centre = (lo + hi) / 2;
  v.radius = std::max((hi - lo).norm() / 2, 0.5);
  // A room (all the geometry within 12 m on x and y): from above its corner on the sensors'
  // side (the -x,-y one by default), the near walls and ceiling cut away. A larger scene (a
  // street, a hall) scanned from its edge: from behind the sensors, the way the scanner looked,
  // with nothing cut (ceilings are left out as planes). 47 degrees up either way.
  const Eigen::Vector2d ext = (hi - lo).head<2>(), full_ext = (full_hi - full_lo).head<2>();
  Eigen::Vector2d side(-0.55, -0.75);
  bool from_sensor = false;
  if (!sensors.empty()) {
    Eigen::Vector3d s = Eigen::Vector3d::Zero();
    for (const auto& p : sensors) s += p;
    s /= static_cast<double>(sensors.size());
    const Eigen::Vector2d off = (s - v.centre).head<2>();
    bool inside = true;  // in the middle of the box (15% margins)
    for (int a = 0; a < 2; ++a) {
      inside = inside && std::abs(off[a]) < 0.35 * ext[a];
      if (off[a] > 0.1 * ext[a]) side[a] = -side[a];  // the corner on the sensors' side
    }
    if (!inside && std::max(full_ext.x(), full_ext.y()) > 12.0 && off.norm() > 1e-6) {
      from_sensor = true;
      side = off;
      v.centre.head<2>() += 0.3 * off;  // aim back towards the sensors: their surroundings show
    }
  }
  side.normalize();
  const Eigen::Vector3d dir = Eigen::Vector3d(side.x() * 0.93, side.y() * 0.93, 1.0).normalized();
  if (from_sensor) {
    v.eye = v.centre + dir * (3.0 * v.radius);
  } else {
    v.eye = v.centre + dir * (2.2 * v.radius);
    v.near = 1.85 * v.radius;
  }
  return v;
}

void render_map_png(const std::string& path, const DualMap& map, int width, int height) {
  std::vector<uint8_t> rgb(3 * static_cast<size_t>(width) * height, 255);
  sim::TriangleMesh mesh;
  std::vector<int> colour_id;  // per triangle: plane id, 0 = voxel
  const auto& tv = map.plane_triangles();
  mesh.vertices = tv;
  for (size_t t = 0; t < map.plane_triangle_ids().size(); ++t) {
    const int id = map.plane_triangle_ids()[t];
    // Ceilings (planes facing down, seen from below) would hide the room from above: left out.
    if (map.planes()[id - 1].plane.n.z() < -0.9) continue;
    for (int k = 0; k < 3; ++k) mesh.indices.push_back(static_cast<uint32_t>(3 * t + k));
    colour_id.push_back(id);
  }
  const PlyMesh vox = voxels_mesh(map);
  const uint32_t base = static_cast<uint32_t>(mesh.vertices.size() / 3);
  mesh.vertices.insert(mesh.vertices.end(), vox.vertices.begin(), vox.vertices.end());
  for (uint32_t f : vox.faces) mesh.indices.push_back(base + f);
  colour_id.resize(mesh.indices.size() / 3, 0);
  mesh.tri_label.assign(colour_id.size(), 1);
  mesh.tri_surface.assign(colour_id.size(), 0);
  if (!colour_id.empty()) {
    const RenderView view = choose_render_view(mesh.vertices, map.scan_origins());
    const sim::RayScene scene(std::move(mesh));
    const Eigen::Vector3d& eye = view.eye;
    const double radius = view.radius;
    const Eigen::Vector3d fwd = (view.centre - eye).normalized();
    const Eigen::Vector3d right = fwd.cross(Eigen::Vector3d::UnitZ()).normalized();
    const Eigen::Vector3d up = right.cross(fwd);
    const double tan_half = std::tan(25.0 * M_PI / 180.0);
    const double near = view.near;
    const float nearf = static_cast<float>(near);
    const Eigen::Vector3d light = Eigen::Vector3d(0.3, 0.2, 1.0).normalized();
    (void)light;
    for (int y = 0; y < height; ++y)
      for (int x0 = 0; x0 < width; x0 += 16) {
        sim::RayPacket16 pk;
        pk.count = std::min(16, width - x0);
        pk.tfar = static_cast<float>(6 * radius);
        for (int l = 0; l < pk.count; ++l) {
          const double sx = (2.0 * (x0 + l + 0.5) / width - 1) * tan_half * width / height;
          const double sy = (1 - 2.0 * (y + 0.5) / height) * tan_half;
          const Eigen::Vector3d d = (fwd + right * sx + up * sy).normalized();
          const Eigen::Vector3d o = eye + d * near;
          for (int a = 0; a < 3; ++a) {
            pk.org[a][l] = static_cast<float>(o[a]);
            pk.dir[a][l] = static_cast<float>(d[a]);
          }
        }
        (void)nearf;
        scene.intersect16(pk);
        for (int l = 0; l < pk.count; ++l) {
          if (pk.prim[l] < 0) continue;
          uint8_t c[3] = {150, 150, 150};
          const int id = colour_id[static_cast<size_t>(pk.prim[l])];
          if (id > 0) plane_colour(id, c);
          const double shade = 0.35 + 0.65 * pk.cos_incidence[l];
          uint8_t* px = &rgb[3 * (static_cast<size_t>(y) * width + x0 + l)];
          for (int a = 0; a < 3; ++a) px[a] = static_cast<uint8_t>(std::lround(c[a] * shade));
        }
      }
  }
  write_png(path, width, height, rgb);
}

void write_dual_map(const std::string& dir, const DualMap& map) {
  ensure_output_dir(dir);
  const std::filesystem::path d(dir);
  write_bt_file((d / "map.bt").string(), map.octree());
  write_ply((d / "planes.ply").string(), planes_mesh(map));
  write_ply((d / "voxels.ply").string(), voxels_mesh(map));
  const std::string json = map_json(map);
  write_file_atomic((d / "map.json").string(), [&](std::ostream& out) { out << json; }, false);
  render_map_png((d / "map.png").string(), map);
}

}  // namespace dualmap
