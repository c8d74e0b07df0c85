// Every input the libFuzzer targets found (tests/fuzz/regressions/<parser>/<name>) replayed
// through the same check as the fuzz target (tests/fuzz/fuzz_checks.hpp), plus a readable test
// of each fix. The fuzz checks abort on a broken invariant, so a regression kills this test.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>

#include "fuzz/fuzz_checks.hpp"
#include "host/core/error.hpp"
#include "io_test_util.hpp"

namespace dualmap {
namespace {

namespace fs = std::filesystem;

using Check = void (*)(const uint8_t*, size_t);
const std::map<std::string, Check> kChecks = {
    {"pcd", &fuzz::check_pcd},           {"threedtk", &fuzz::check_threedtk},
    {"threedtk_pose", &fuzz::check_threedtk_pose}, {"ply", &fuzz::check_ply},
    {"scene_json", &fuzz::check_scene_json}, {"pose_list", &fuzz::check_pose_list}};

TEST(FuzzRegressions, EveryFoundInputPassesItsTargetsCheck) {
  const fs::path root = fs::path(DUALMAP_SOURCE_DIR) / "tests" / "fuzz" / "regressions";
  ASSERT_TRUE(fs::is_directory(root)) << root;
  size_t replayed = 0;
  for (const auto& dir : fs::directory_iterator(root)) {
    const auto check = kChecks.find(dir.path().filename().string());
    ASSERT_NE(check, kChecks.end()) << "no fuzz target called " << dir.path().filename();
    for (const auto& file : fs::directory_iterator(dir.path())) {
      SCOPED_TRACE(file.path().string());
      const std::vector<uint8_t> bytes = testing_io::read_bytes(file.path());
      EXPECT_NO_THROW(check->second(bytes.data(), bytes.size()));
      ++replayed;
    }
  }
  EXPECT_GE(replayed, 2u);
}

TEST(FuzzRegressions, NanFloatColourReadsAsZero) {
  // Found by fuzz_ply: a NaN float colour was cast to uchar (undefined behaviour).
  std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
      "property float z\nproperty float red\nproperty float green\nproperty float blue\n"
      "end_header\n0 0 0 nan 0.5 2\n1 0 0 -1 inf 1\n";
  const PlyMesh m = parse_ply("nan.ply", std::vector<uint8_t>(ply.begin(), ply.end()));
  ASSERT_EQ(m.colours.size(), 6u);
  EXPECT_EQ(m.colours[0], 0);    // nan
  EXPECT_EQ(m.colours[1], 128);  // 0.5 * 255 rounded
  EXPECT_EQ(m.colours[2], 255);  // 2 clamped
  EXPECT_EQ(m.colours[3], 0);    // -1 clamped
  EXPECT_EQ(m.colours[4], 255);  // inf clamped
}

TEST(FuzzRegressions, ASecondVertexElementIsAnError) {
  // Found by fuzz_ply: a coloured and an uncoloured vertex element gave colours for only some
  // vertices (an inconsistent mesh).
  std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
      "property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
      "element vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n"
      "0 0 0 1 2 3\n1 1 1\n";
  try {
    parse_ply("twice.ply", std::vector<uint8_t>(ply.begin(), ply.end()));
    FAIL() << "accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.problem(), "element vertex appears twice");
  }
}

TEST(FuzzRegressions, SegmentIdBeyondInt32IsAnError) {
  // A uint segment id of 4e9 was cast from double to int32 (undefined behaviour).
  std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
      "property uint segment\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 4000000000\n";
  EXPECT_THROW(parse_ply("seg.ply", std::vector<uint8_t>(ply.begin(), ply.end())), Error);
}

TEST(FuzzRegressions, JsonNumberOverflowIsAnErrorNamingTheFile) {
  // Found by fuzz_scene_json: nlohmann's out_of_range (not parse_error) escaped the reader.
  try {
    sim::parse_scene_json(R"({"primitives": [{"type": "box", "size": [1e999, 1, 1]}]})", "big.json");
    FAIL() << "accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.subject(), "big.json");
    EXPECT_NE(e.problem().find("invalid JSON"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace dualmap
