#pragma once
// Writes a PlanarMesh as planes.ply, reads it back with the project's PLY reader and checks it:
// the same vertices and faces (planar triangles, then seams with segment 0), every face three
// distinct in-range vertices and a height (twice the area over the longest edge) of at least
// min_height metres: no degenerate triangle.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <filesystem>
#include <string>

#include "host/io/ply.hpp"
#include "host/simplify/planes_ply.hpp"

namespace dualmap {

inline void expect_valid_planes_ply(const PlanarMesh& pm, const std::string& tag,
                                    double min_height = 1e-8) {
  const std::string path =
      (std::filesystem::temp_directory_path() / ("dualmap_planes_" + tag + ".ply")).string();
  write_planes_ply(path, pm);
  const PlyMesh back = read_ply(path);
  std::filesystem::remove(path);
  std::vector<uint32_t> faces = pm.tri;
  faces.insert(faces.end(), pm.seam_tri.begin(), pm.seam_tri.end());
  std::vector<int32_t> seg = pm.segment;
  seg.resize(faces.size() / 3, 0);
  EXPECT_EQ(back.vertices, pm.xyz) << tag;
  EXPECT_EQ(back.faces, faces) << tag;
  EXPECT_EQ(back.face_segment, seg) << tag;
  size_t bad = 0;
  double lowest = INFINITY;
  for (size_t f = 0; f < back.face_count(); ++f) {
    const uint32_t* v = &back.faces[3 * f];
    if (v[0] == v[1] || v[1] == v[2] || v[0] == v[2] || std::max({v[0], v[1], v[2]}) >=
                                                            back.vertex_count()) {
      ++bad;
      continue;
    }
    auto p = [&](uint32_t i) {
      return Eigen::Vector3d(back.vertices[3 * i], back.vertices[3 * i + 1],
                             back.vertices[3 * i + 2]);
    };
    const Eigen::Vector3d a = p(v[0]), b = p(v[1]), c = p(v[2]);
    const double longest = std::max({(b - a).norm(), (c - a).norm(), (c - b).norm()});
    const double height = longest > 0 ? (b - a).cross(c - a).norm() / longest : 0.0;
    lowest = std::min(lowest, height);
    bad += !(height >= min_height);
  }
  EXPECT_EQ(bad, 0u) << tag << ": degenerate faces, lowest height " << lowest << " m";
}

}  // namespace dualmap
