// `dualmap segment` end to end: every registered method writes the four outputs on a small
// scan; an unknown method or missing input is a clear error before any work is done.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_run.hpp"
#include "host/core/scan.hpp"
#include "host/io/pcd.hpp"
#include "host/io/scan_io.hpp"
#include "host/seg/methods.hpp"

namespace dualmap {
namespace {

namespace fs = std::filesystem;

using testing_cli::CliRun;
constexpr auto run = testing_cli::run_dualmap;

class SegmentCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("dualmap_segment_cli_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    // A 40 x 60 scan of a floor and a wall meeting at a right angle, seen from 1.5 m up.
    Scan s;
    s.resize(40, 60);
    s.viewpoint.t = Eigen::Vector3d(0, 0, 1.5);
    for (int r = 0; r < 40; ++r)
      for (int c = 0; c < 60; ++c) {
        const size_t i = static_cast<size_t>(r) * 60 + c;
        const float y = -1.5f + 0.05f * c;
        const bool wall = r >= 20;
        s.xyz[3 * i] = wall ? 3.0f : 1.0f + 0.1f * r;
        s.xyz[3 * i + 1] = y;
        // Scan frame: the sensor at the origin (kernels' sensor_origin), 1.5 m above the floor.
        s.xyz[3 * i + 2] = (wall ? 0.05f * (r - 19) : 0.0f) - 1.5f;
      }
    scan_ = (dir_ / "scan.pcd").string();
    write_pcd(scan_, pcd_from_scan(s), PcdEncoding::binary);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
  std::string scan_;
};

TEST_F(SegmentCli, UnknownMethodIsAClearErrorBeforeAnyWork) {
  const fs::path out = dir_ / "out";
  const CliRun r = run("segment " + scan_ + " --method nosuch --out " + out.string());
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("--method: unknown or not yet available method 'nosuch'"),
            std::string::npos)
      << r.out;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(SegmentCli, MissingInputIsAnError) {
  CliRun r = run("segment " + (dir_ / "none.pcd").string() + " --method cupec --out " +
                 (dir_ / "o").string());
  EXPECT_EQ(r.status, 1) << r.out;
  r = run("segment --method cupec --out " + (dir_ / "o").string());  // neither IN nor --scene
  EXPECT_EQ(r.status, 1) << r.out;
  const CliRun help = run("segment --help");
  EXPECT_EQ(help.status, 0);
  for (const char* opt : {"--method", "--sigma-p", "--sigma-n", "--min-size", "--backend",
                          "--threads", "--seed", "--simplify", "--out", "--scene"})
    EXPECT_NE(help.out.find(opt), std::string::npos) << opt;
}

TEST_F(SegmentCli, EveryRegisteredMethodWritesTheFourOutputs) {
  if (segment_methods().empty()) GTEST_SKIP() << "no segmentation method registered yet";
  for (const SegmentMethod& m : segment_methods()) {
    const fs::path out = dir_ / ("out_" + m.name);
    const CliRun r = run("segment " + scan_ + " --method " + m.name + " --backend serial --out " +
                         out.string());
    ASSERT_EQ(r.status, 0) << m.name << ":\n" << r.out;
    EXPECT_NE(r.out.find("segments: "), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("mesh"), std::string::npos) << r.out;
    for (const char* f : {"labels.pcd", "surfels.json", "segments.ply", "segments.png"})
      EXPECT_TRUE(fs::is_regular_file(out / f)) << m.name << " " << f;
    const PcdCloud cloud = read_pcd((out / "labels.pcd").string());
    EXPECT_EQ(cloud.width, 60u);
    EXPECT_EQ(cloud.height, 40u);
    EXPECT_GE(cloud.field_index("label"), 0);
    std::ifstream js(out / "surfels.json");
    const nlohmann::json j = nlohmann::json::parse(js);
    EXPECT_GE(j["segments"].size(), 2u) << m.name << ": a floor and a wall";
  }
}

TEST_F(SegmentCli, ThreeDtkFramePcdSegmentsLikeTheMetricScan) {
  // The same scan written in 3DTK's frame and centimetres (x right, y up, z forward; README
  // 'Frames and units'): with --3dtk-frame it must give the labels of the metric scan.
  Scan s = read_scan(scan_);
  for (size_t i = 0; i < s.size(); ++i) {
    const float x = s.xyz[3 * i], y = s.xyz[3 * i + 1], z = s.xyz[3 * i + 2];
    s.xyz[3 * i] = -y * 100.0f;
    s.xyz[3 * i + 1] = z * 100.0f;
    s.xyz[3 * i + 2] = x * 100.0f;
  }
  const std::string tdtk = (dir_ / "scan_3dtk.pcd").string();
  write_pcd(tdtk, pcd_from_scan(s), PcdEncoding::binary);
  const fs::path a = dir_ / "metric", b = dir_ / "converted";
  ASSERT_EQ(run("segment " + scan_ + " --method cupec --backend serial --out " + a.string()).status, 0);
  const CliRun r = run("segment " + tdtk + " --3dtk-frame --method cupec --backend serial --out " +
                       b.string());
  ASSERT_EQ(r.status, 0) << r.out;
  const Scan la = read_scan((a / "labels.pcd").string());
  const Scan lb = read_scan((b / "labels.pcd").string());
  ASSERT_EQ(la.label.size(), lb.label.size());
  EXPECT_EQ(la.label, lb.label);
  EXPECT_FALSE(la.label.empty());
}

}  // namespace
}  // namespace dualmap
