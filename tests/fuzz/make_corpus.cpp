// Writes the seed corpora of the fuzz targets: small slices of the real scans in
// shared/data/real (re-encoded in every PCD encoding) plus generated files covering every
// optional field, type and encoding the readers know.
//   fuzz_make_corpus OUT_DIR [SHARED_DATA_DIR]  ->  OUT_DIR/{pcd,threedtk,pose,ply,scene,poses}/
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "host/core/error.hpp"
#include "host/io/io_util.hpp"
#include "host/io/pcd.hpp"
#include "host/io/ply.hpp"
#include "host/sim/builtin_scenes.hpp"
#include "host/sim/scene_json.hpp"

namespace fs = std::filesystem;
using namespace dualmap;

namespace {

void put(const fs::path& file, const std::vector<uint8_t>& bytes) {
  fs::create_directories(file.parent_path());
  std::ofstream(file, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()),
                                              static_cast<std::streamsize>(bytes.size()));
}
void put(const fs::path& file, const std::string& text) {
  put(file, std::vector<uint8_t>(text.begin(), text.end()));
}

/// rows x cols window of `c` starting at (r0, c0) (clamped), same fields and header.
PcdCloud window(const PcdCloud& c, uint32_t r0, uint32_t c0, uint32_t rows, uint32_t cols) {
  PcdCloud w = c;
  r0 = std::min(r0, c.height - 1);
  c0 = std::min(c0, c.width - 1);
  w.height = std::min(rows, c.height - r0);
  w.width = std::min(cols, c.width - c0);
  w.allocate();
  const size_t pb = c.point_bytes();
  for (uint32_t r = 0; r < w.height; ++r)
    for (uint32_t k = 0; k < w.width; ++k)
      std::copy_n(&c.data[((r0 + r) * size_t{c.width} + c0 + k) * pb], pb,
                  &w.data[(r * size_t{w.width} + k) * pb]);
  return w;
}

void pcd_all_encodings(const fs::path& dir, const std::string& stem, const PcdCloud& c) {
  for (PcdEncoding e : {PcdEncoding::ascii, PcdEncoding::binary, PcdEncoding::binary_compressed})
    put(dir / (stem + "-" + pcd_encoding_name(e) + ".pcd"), format_pcd(c, e));
}

/// A cloud with every field type and size the reader supports, COUNT > 1 included.
PcdCloud all_types_cloud() {
  PcdCloud c;
  c.fields = {{"x", 'F', 4, 1},     {"y", 'F', 4, 1},     {"z", 'F', 8, 1},
              {"label", 'U', 4, 1}, {"range", 'F', 4, 1}, {"intensity", 'U', 1, 1},
              {"normal_x", 'F', 4, 1}, {"normal_y", 'F', 4, 1}, {"normal_z", 'F', 4, 1},
              {"h", 'I', 2, 3},     {"u", 'U', 8, 1},     {"i", 'I', 8, 2}};
  c.width = 5;
  c.height = 3;
  c.allocate();
  for (size_t i = 0; i < c.points(); ++i)
    for (int f = 0; f < static_cast<int>(c.fields.size()); ++f)
      for (int e = 0; e < c.fields[f].count; ++e)
        c.set_value(i, f, e, i == 4 && f < 3 ? std::nan("") : 0.25 * static_cast<double>(i + f + e));
  return c;
}

PlyMesh small_mesh(bool colours, bool faces) {
  PlyMesh m;
  for (int i = 0; i < 15; ++i) m.vertices.push_back(0.5f * static_cast<float>(i % 7) - 1.0f);
  if (colours)
    for (int i = 0; i < 15; ++i) m.colours.push_back(static_cast<uint8_t>(17 * i));
  if (faces) {
    m.faces = {0, 1, 2, 2, 3, 4, 4, 1, 0};
    m.face_segment = {3, 3, -1};
  }
  return m;
}

}  // namespace

int main(int argc, char** argv) try {
  if (argc < 2) {
    std::cerr << "usage: fuzz_make_corpus OUT_DIR [SHARED_DATA_DIR]\n";
    return 2;
  }
  const fs::path out = argv[1];
  const fs::path real = argc > 2 ? fs::path(argv[2]) / "real" : fs::path();

  // PCD: windows of the real scans (their own headers, fields and encodings re-encoded three
  // ways), a generated cloud of every type, an unorganized cloud and an empty one.
  const fs::path pcd = out / "pcd";
  if (!real.empty() && fs::exists(real)) {
    for (const auto& entry : fs::directory_iterator(real)) {
      if (entry.path().extension() != ".pcd") continue;
      const PcdCloud c = read_pcd(entry.path().string());
      const std::string stem = entry.path().stem().string();
      pcd_all_encodings(pcd, stem + "-top", window(c, 0, 0, 2, 6));
      pcd_all_encodings(pcd, stem + "-mid", window(c, c.height / 2, c.width / 2, 4, 5));
    }
  }
  pcd_all_encodings(pcd, "all-types", all_types_cloud());
  PcdCloud flat = all_types_cloud();
  flat.width = static_cast<uint32_t>(flat.points());
  flat.height = 1;
  flat.viewpoint_in_header = false;
  pcd_all_encodings(pcd, "unorganized", flat);
  PcdCloud empty = all_types_cloud();
  empty.width = 0;
  empty.allocate();
  pcd_all_encodings(pcd, "empty", empty);

  // 3DTK: the first lines of the real scan (one scanner line and a bit), a tiny tilt-unit grid.
  const fs::path tdtk = out / "threedtk";
  if (!real.empty() && fs::exists(real / "3dtk-scan000.3d")) {
    const std::vector<uint8_t> b = io::read_file_bytes((real / "3dtk-scan000.3d").string());
    size_t cut = 0, lines = 0;
    while (cut < b.size() && lines < 400) lines += b[cut++] == '\n';
    put(tdtk / "real-head.3d", std::vector<uint8_t>(b.begin(), b.begin() + static_cast<long>(cut)));
    put(out / "pose" / "real.pose", io::read_file_bytes((real / "3dtk-scan000.pose").string()));
  }
  {
    // 3 tilt rows x 5 beams at 1 degree, 3DTK frame (x right, y up, z forward), cm.
    std::string t;
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 5; ++k) {
        const double beam = k * M_PI / 180.0, tilt = r * 0.5 * M_PI / 180.0, range = 500.0;
        const double x = -range * std::sin(beam), f = range * std::cos(beam);
        t += io::format_double(x) + " " + io::format_double(f * std::sin(tilt)) + " " +
             io::format_double(f * std::cos(tilt)) + " " + std::to_string(10 * k) + "\n";
      }
    put(tdtk / "grid.3d", t);
    put(tdtk / "noreturn.3d", "3276.7 0 0\n1 2 3\n");
  }
  put(out / "pose" / "synthetic.pose", "120.5 -3 4e1\n0 90.0 -45\n");

  // PLY: every encoding the writer has plus a hand-written big-endian file and a quad mesh.
  const fs::path ply = out / "ply";
  for (PlyEncoding e : {PlyEncoding::ascii, PlyEncoding::binary_little_endian})
    for (int v = 0; v < 3; ++v) {
      const std::string name = std::string(e == PlyEncoding::ascii ? "ascii" : "binle") + "-" +
                               std::to_string(v) + ".ply";
      put(ply / name, format_ply(small_mesh(v != 1, v != 2), e));
    }
  put(ply / "quads-floatcolour.ply",
      "ply\nformat ascii 1.0\ncomment quads\nelement vertex 5\nproperty double x\nproperty double y\n"
      "property double z\nproperty float red\nproperty float green\nproperty float blue\n"
      "element face 1\nproperty list uint short vertex_index\nproperty short segment\n"
      "element extra 1\nproperty int foo\nend_header\n0 0 0 1 0 0\n1 0 0 0 1 0\n1 1 0 0 0 1\n"
      "0 1 0 0.5 0.5 0.5\n0 0 1 0 0 0\n4 0 1 2 3 7\n42\n");
  {
    std::string be = "ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty float x\n"
                     "property float y\nproperty float z\nelement face 1\n"
                     "property list uchar int vertex_indices\nend_header\n";
    const float vs[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    for (float f : vs) {
      uint32_t u;
      std::memcpy(&u, &f, 4);
      for (int s = 24; s >= 0; s -= 8) be.push_back(static_cast<char>(u >> s));
    }
    be.push_back(3);
    for (uint32_t i : {0u, 1u, 2u})
      for (int s = 24; s >= 0; s -= 8) be.push_back(static_cast<char>(i >> s));
    put(ply / "bigendian.ply", be);
  }

  // Scene JSON: every built-in scene as JSON, plus one with every primitive kind.
  const fs::path scene = out / "scene";
  for (const std::string& name : sim::builtin_scene_names())
    put(scene / (name + ".json"), sim::scene_to_json(sim::builtin_scene(name, 3, 4)).dump(1));
  put(scene / "kinds.json",
      R"({"name":"kinds","sensor":{"position":[0,0,1],"yaw_deg":10},"primitives":[)"
      R"({"type":"quad","size":[1,2],"position":[3,0,0],"rotation_deg":[0,90,0]},)"
      R"({"type":"hinge","size":[1,1],"angle_deg":60,"position":[4,1,0],"yaw_deg":30},)"
      R"({"type":"cylinder","radius":0.3,"height":1,"caps":false,"position":[2,-2,0]},)"
      R"({"type":"sphere","radius":0.4,"planar":false,"position":[3,2,1]},)"
      R"({"type":"torus","radius":0.5,"minor_radius":0.1,"position":[5,0,1]},)"
      R"({"type":"stairs","steps":3,"size":[1,0.3,0.2],"position":[6,0,0]},)"
      R"({"type":"room","size":[10,8,3],"openings":[{"wall":"east","center":0,"width":1,"height":2}]}]})");

  // Pose lists.
  put(out / "poses" / "two.txt", "# x y z qx qy qz qw\n0 0 1.2 0 0 0 1\n\n1.5 -2 1.2 0 0 0.7071068 0.7071068 # yaw 90\n");
  put(out / "poses" / "one.txt", "1e-3 +2 -3.5 0.5 0.5 0.5 0.5");
  std::cout << "corpora written to " << out.string() << "\n";
  return 0;
} catch (const std::exception& e) {
  std::cerr << "fuzz_make_corpus: " << e.what() << "\n";
  return 1;
}
