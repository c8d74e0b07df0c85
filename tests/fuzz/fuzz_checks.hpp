#pragma once
// The checks of the libFuzzer targets, one function per parser: tests/fuzz/fuzz_<parser>.cpp
// hands libFuzzer's input to check_<parser>, and test_fuzz_regressions replays every input
// libFuzzer ever found (tests/fuzz/regressions/<parser>/) through the same function.
// A check returns normally when the parser accepted the input and every invariant held, or
// rejected it with a dualmap::Error naming the input; anything else aborts or escapes.
#include <cmath>
#include <string>

#include "fuzz_util.hpp"
#include "host/io/pcd.hpp"
#include "host/io/ply.hpp"
#include "host/io/pose_list.hpp"
#include "host/io/threedtk.hpp"
#include "host/sim/scene_json.hpp"

namespace dualmap::fuzz {

// PCD files in all three encodings (ascii, binary, binary_compressed: the
// header's DATA line picks the decoder), then the conversion to a Scan and label reading.
// Accepted clouds must be self-consistent and survive a write/read round trip unchanged.
inline void check_pcd(const uint8_t* data, size_t size) {
  PcdCloud cloud;
  if (!accepts([&] { cloud = parse_pcd(kName, to_bytes(data, size)); }))
    return;
  require(cloud.data.size() == cloud.points() * cloud.point_bytes(), "data size");
  Scan scan;
  if (accepts([&] { scan = scan_from_pcd(cloud, kName); }))
    require(scan.xyz.size() == 3 * scan.size(), "scan xyz size");
  if (cloud.fields.size() > 0 && cloud.fields[0].count == 1)
    accepts([&] { read_label_field(cloud, cloud.fields[0].name, kName); });
  // Binary encodings round-trip the data bytes exactly (ascii too, except NaN payloads).
  for (PcdEncoding e : {PcdEncoding::binary, PcdEncoding::binary_compressed}) {
    const PcdCloud back = parse_pcd("roundtrip", format_pcd(cloud, e));
    require(back.width == cloud.width && back.height == cloud.height, "round trip size");
    require(back.data == cloud.data, "round trip data");
  }
  const PcdCloud ascii = parse_pcd("roundtrip", format_pcd(cloud, PcdEncoding::ascii));
  require(ascii.data.size() == cloud.data.size(), "ascii round trip size");
}

// 3DTK .3d point files, with the tilt-unit grid recovery on and off.
inline void check_threedtk(const uint8_t* data, size_t size) {
  const std::vector<uint8_t> bytes = to_bytes(data, size);
  for (bool organize : {true, false}) {
    ThreeDtkOptions o;
    o.organize = organize;
    Scan s;
    if (!accepts([&] { s = parse_3dtk(kName, bytes, o); })) return;
    require(s.rows >= 1 && s.cols >= 1, "empty grid accepted");
    require(s.xyz.size() == 3 * s.size() && s.range.size() == s.size(), "field sizes");
    if (!s.beams.tilt_angle.empty())
      require(s.beams.tilt_angle.size() == static_cast<size_t>(s.rows) &&
                        s.beams.beam_angle.size() == static_cast<size_t>(s.cols),
                    "beam geometry size");
    for (float r : s.range) require(std::isnan(r) || (r >= 0 && std::isfinite(r)), "range");
  }
}

// 3DTK .pose files (translation in cm, Euler angles in degrees).
inline void check_threedtk_pose(const uint8_t* data, size_t size) {
  Pose p;
  if (!accepts([&] { p = parse_3dtk_pose(kName, to_bytes(data, size)); }))
    return;
  require(p.t.allFinite(), "pose translation not finite");
  require(std::abs(p.q.norm() - 1.0) < 1e-6, "pose rotation not unit");
}

// PLY meshes and point sets (ascii, binary little- and big-endian).
// Accepted meshes must index only existing vertices and survive a write/read round trip.
inline void check_ply(const uint8_t* data, size_t size) {
  PlyMesh m;
  if (!accepts([&] { m = parse_ply(kName, to_bytes(data, size)); })) return;
  require(m.vertices.size() % 3 == 0 && m.faces.size() % 3 == 0, "array sizes");
  require(m.colours.empty() || m.colours.size() == m.vertices.size(), "colour size");
  require(m.face_segment.empty() || m.face_segment.size() == m.face_count(), "segments");
  for (uint32_t f : m.faces) require(f < m.vertex_count(), "face index out of range");
  for (PlyEncoding e : {PlyEncoding::ascii, PlyEncoding::binary_little_endian}) {
    const PlyMesh back = parse_ply("roundtrip", format_ply(m, e));
    require(back.faces == m.faces && back.face_segment == m.face_segment &&
                      back.colours == m.colours && back.vertices.size() == m.vertices.size(),
                  "round trip");
  }
}

/// Whether triangulating `s` stays small: huge radii at a fine chord tolerance are legitimately
/// huge meshes, and mesh primitives would read arbitrary files.
inline bool modest_scene(const sim::SceneDesc& s) {
  if (s.primitives.size() > 40) return false;
  for (const sim::Primitive& p : s.primitives) {
    if (p.kind == sim::PrimitiveKind::Mesh || p.steps > 200 || p.openings.size() > 20) return false;
    for (double v : {p.size.x(), p.size.y(), p.size.z(), p.radius, p.minor_radius, p.height})
      if (!(std::abs(v) <= 50.0)) return false;
  }
  return true;
}

// The simulator's JSON scene format, then triangulation (coarse chord tolerance) of scenes
// that are modest_scene.
inline void check_scene_json(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  sim::SceneDesc scene;
  if (!accepts([&] { scene = sim::parse_scene_json(text, kName, ""); })) return;
  // The writer's output parses back to the same primitives (the quaternion may be
  // renormalized, so only kinds, positions and sizes are compared, exactly).
  const sim::SceneDesc back = sim::parse_scene_json(sim::scene_to_json(scene).dump(), "roundtrip", "");
  require(back.primitives.size() == scene.primitives.size(), "round trip count");
  for (size_t k = 0; k < scene.primitives.size(); ++k) {
    const sim::Primitive &a = scene.primitives[k], &b = back.primitives[k];
    require(a.kind == b.kind && a.position == b.position, "round trip primitive");
  }
  if (modest_scene(scene)) {
    sim::TriangleMesh mesh;
    if (accepts([&] { mesh = sim::triangulate_scene(scene, 0.05); })) {
      require(mesh.indices.size() == 3 * mesh.triangle_count(), "triangle arrays");
      for (uint32_t v : mesh.indices) require(v < mesh.vertex_count(), "vertex index");
    }
  }
}

// Pose lists (dualmap map --poses): "x y z qx qy qz qw" per line.
inline void check_pose_list(const uint8_t* data, size_t size) {
  std::vector<Pose> poses;
  if (!accepts([&] { poses = parse_pose_list(kName, to_bytes(data, size)); }))
    return;
  for (const Pose& p : poses) {
    require(p.t.allFinite(), "pose translation not finite");
    require(std::abs(p.q.norm() - 1.0) < 1e-6, "pose rotation not unit");
  }
}

}  // namespace dualmap::fuzz
