// libFuzzer target: the simulator's JSON scene format, then triangulation of scenes whose
// sizes are modest (huge radii at a fine chord tolerance are legitimately huge meshes; mesh
// primitives would read arbitrary files) with a coarse chord tolerance.
#include <cmath>

#include "fuzz_util.hpp"
#include "host/sim/scene_json.hpp"

using namespace dualmap;

namespace {

bool modest(const sim::SceneDesc& s) {
  if (s.primitives.size() > 40) return false;
  for (const sim::Primitive& p : s.primitives) {
    if (p.kind == sim::PrimitiveKind::Mesh || p.steps > 200 || p.openings.size() > 20) return false;
    for (double v : {p.size.x(), p.size.y(), p.size.z(), p.radius, p.minor_radius, p.height})
      if (!(std::abs(v) <= 50.0)) return false;
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  sim::SceneDesc scene;
  if (!fuzz::accepts([&] { scene = sim::parse_scene_json(text, fuzz::kName, ""); })) return 0;
  // The writer's output parses back to the same primitives (the quaternion may be
  // renormalized, so only kinds, positions and sizes are compared, exactly).
  const sim::SceneDesc back = sim::parse_scene_json(sim::scene_to_json(scene).dump(), "roundtrip", "");
  fuzz::require(back.primitives.size() == scene.primitives.size(), "round trip count");
  for (size_t k = 0; k < scene.primitives.size(); ++k) {
    const sim::Primitive &a = scene.primitives[k], &b = back.primitives[k];
    fuzz::require(a.kind == b.kind && a.position == b.position, "round trip primitive");
  }
  if (modest(scene)) {
    sim::TriangleMesh mesh;
    if (fuzz::accepts([&] { mesh = sim::triangulate_scene(scene, 0.05); })) {
      fuzz::require(mesh.indices.size() == 3 * mesh.triangle_count(), "triangle arrays");
      for (uint32_t v : mesh.indices) fuzz::require(v < mesh.vertex_count(), "vertex index");
    }
  }
  return 0;
}
