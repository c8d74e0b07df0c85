// dualmap batch: inputs, sharding, the pipeline (every scan's outputs, failures recorded and
// skipped, --resume, no temporary left, batch.json) with a test-only method, and the CLI
// (option errors; identical outputs to `dualmap segment` when a method is registered).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "cli_run.hpp"
#include "host/batch/batch_inputs.hpp"
#include "host/batch/run_batch.hpp"
#include "host/core/error.hpp"
#include "host/core/plane.hpp"
#include "host/core/scan.hpp"
#include "host/io/scan_io.hpp"
#include "host/pipeline/segment_scan.hpp"
#include "host/seg/outputs.hpp"

namespace dualmap {
namespace {

namespace fs = std::filesystem;
using batch::BatchInput;
using batch::ScanStatus;

using testing_cli::CliRun;
constexpr auto run = testing_cli::run_dualmap;

// A 30 x 40 scan of a floor (rows < 12) and a wall at x = wall_x, seen from 1.5 m up.
Scan floor_and_wall(float wall_x) {
  Scan s;
  s.resize(30, 40);
  s.viewpoint.t = Eigen::Vector3d(0, 0, 1.5);
  for (int r = 0; r < 30; ++r)
    for (int c = 0; c < 40; ++c) {
      const size_t i = static_cast<size_t>(r) * 40 + c;
      const bool wall = r >= 12;
      s.xyz[3 * i] = wall ? wall_x : 1.0f + 0.1f * r;
      s.xyz[3 * i + 1] = -1.0f + 0.05f * c;
      s.xyz[3 * i + 2] = wall ? 0.05f * (r - 11) : 0.0f;
    }
  return s;
}

// Test-only method (the real ones are tested in their own suites): points with z == 0 form
// segment 1 (floor), the rest segment 2 (wall); least-squares planes.
Segmentation floor_wall_method(const Exec&, const Scan& scan, const Mesh&, const Normals&,
                               const SegmentOptions&) {
  Segmentation seg;
  seg.label.assign(scan.size(), 0);
  PlaneMoments m[2];
  for (size_t i = 0; i < scan.size(); ++i) {
    if (!scan.valid(i)) continue;
    const int k = scan.xyz[3 * i + 2] == 0.0f ? 1 : 2;
    seg.label[i] = k;
    m[k - 1].add(scan.point(i).cast<double>());
  }
  for (const PlaneMoments& pm : m)
    seg.planes.push_back(fit_plane(pm, scan.viewpoint.t - pm.centroid()).plane);
  return seg;
}

const SegmentMethod& test_method() {
  static const SegmentMethod m{"floor_wall_test", "test only", &floor_wall_method, false};
  return m;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

class Batch : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("dualmap_batch_test_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "in");
    for (int k = 0; k < 4; ++k) {
      const fs::path p = dir_ / "in" / ("scan" + std::to_string(k) + ".pcd");
      write_scan_pcd(p.string(), floor_and_wall(2.5f + 0.5f * k));
      inputs_.push_back(p.string());
    }
    config_.out_dir = (dir_ / "out").string();
    config_.jobs = 2;
    config_.progress = nullptr;
  }
  void TearDown() override { fs::remove_all(dir_); }
  // Names in the output folder starting with '.' (temporaries).
  std::vector<std::string> hidden_entries() const {
    std::vector<std::string> h;
    for (const auto& e : fs::recursive_directory_iterator(dir_ / "out"))
      if (e.path().filename().string()[0] == '.') h.push_back(e.path().string());
    return h;
  }
  fs::path dir_;
  std::vector<std::string> inputs_;
  batch::BatchConfig config_;
};

TEST(BatchInputs, ShardSyntaxAndRange) {
  EXPECT_EQ(batch::parse_shard("2/5").index, 2u);
  EXPECT_EQ(batch::parse_shard("2/5").count, 5u);
  for (const char* bad : {"", "3", "1/", "/2", "a/2", "1/b", "-1/2", "1/0", "2/2", "5/3", "1/2/3"})
    EXPECT_THROW(batch::parse_shard(bad), Error) << bad;
}

TEST(BatchInputs, ShardsPartitionTheSortedInputsExactly) {
  std::vector<std::string> paths;
  for (int i = 0; i < 23; ++i) paths.push_back("d/s" + std::to_string((i * 7) % 23) + ".pcd");
  const std::vector<BatchInput> all = batch::prepare_inputs(paths);
  ASSERT_EQ(all.size(), 23u);
  for (size_t i = 1; i < all.size(); ++i) EXPECT_LT(all[i - 1].path, all[i].path);
  for (size_t n = 1; n <= 6; ++n) {
    std::multiset<std::string> seen;
    for (size_t i = 0; i < n; ++i)
      for (const BatchInput& b : batch::select_shard(all, {i, n})) seen.insert(b.path);
    EXPECT_EQ(seen.size(), all.size()) << "N = " << n;  // union = all, nothing twice
    for (const BatchInput& b : all) EXPECT_EQ(seen.count(b.path), 1u) << b.path;
  }
}

TEST(BatchInputs, DuplicateStemsAreAnErrorNamingBoth) {
  try {
    batch::prepare_inputs({"a/scan.pcd", "b/scan.3d", "c/other.pcd"});
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("a/scan.pcd"), std::string::npos) << m;
    EXPECT_NE(m.find("b/scan.3d"), std::string::npos) << m;
  }
  EXPECT_EQ(batch::prepare_inputs({"x/a.pcd", "x/a.pcd"}).size(), 1u);  // a repeat, not a clash
  EXPECT_THROW(batch::prepare_inputs({}), Error);
  EXPECT_THROW(batch::read_list_file("/nonexistent/list.txt"), Error);
}

TEST_F(Batch, EveryScanGetsItsOutputsAndTheReport) {
  const auto records = batch::run_batch(batch::prepare_inputs(inputs_), test_method(), config_);
  ASSERT_EQ(records.size(), 4u);
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(records[k].status, ScanStatus::ok) << records[k].error;
    EXPECT_EQ(records[k].segments, 2);
    const fs::path d = dir_ / "out" / ("scan" + std::to_string(k));
    EXPECT_TRUE(batch::outputs_complete(d.string())) << d;
  }
  EXPECT_TRUE(hidden_entries().empty());
  std::ifstream js(dir_ / "out" / "batch.json");
  const nlohmann::json j = nlohmann::json::parse(js);
  EXPECT_EQ(j["totals"]["scans"], 4);
  EXPECT_EQ(j["totals"]["ok"], 4);
  EXPECT_EQ(j["totals"]["failed"], 0);
  ASSERT_EQ(j["scans"].size(), 4u);
  for (const auto& s : j["scans"]) {
    EXPECT_EQ(s["status"], "ok");
    EXPECT_EQ(s["error"], "");
    EXPECT_EQ(s["segments"], 2);
    EXPECT_EQ(s["rows"], 30);
    for (const char* st : {"read", "mesh", "normals", "method", "surfel graph", "write"})
      EXPECT_GE(s["stage_ms"][st].get<double>(), 0.0) << st;
  }
}

TEST_F(Batch, CorruptScanIsRecordedAndTheOthersAreDone) {
  const fs::path bad = dir_ / "in" / "broken.pcd";
  std::ofstream(bad) << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y\nthis is not a pcd\n";
  inputs_.push_back(bad.string());
  inputs_.push_back((dir_ / "in" / "missing.pcd").string());
  const auto records = batch::run_batch(batch::prepare_inputs(inputs_), test_method(), config_);
  const batch::BatchTotals t = batch::count_records(records, 0);
  EXPECT_EQ(t.ok, 4u);
  EXPECT_EQ(t.failed, 2u);
  for (const auto& r : records) {
    if (r.status != ScanStatus::failed) continue;
    EXPECT_NE(r.error.find(r.input), std::string::npos) << "error names the file: " << r.error;
    EXPECT_FALSE(fs::exists(r.output)) << r.output;
  }
  EXPECT_TRUE(hidden_entries().empty());
  std::ifstream js(dir_ / "out" / "batch.json");
  const nlohmann::json j = nlohmann::json::parse(js);
  EXPECT_EQ(j["totals"]["failed"], 2);
}

TEST_F(Batch, ResumeSkipsCompletedScansOnly) {
  const auto all = batch::prepare_inputs(inputs_);
  batch::run_batch(all, test_method(), config_);
  fs::remove_all(dir_ / "out" / "scan2");                       // never finished
  fs::remove(dir_ / "out" / "scan3" / "segments.png");          // incomplete
  fs::create_directories(dir_ / "out" / ".scan1.tmp");          // interrupted leftover
  config_.resume = true;
  const auto records = batch::run_batch(all, test_method(), config_);
  EXPECT_EQ(records[0].status, ScanStatus::skipped);
  EXPECT_EQ(records[1].status, ScanStatus::skipped);
  EXPECT_EQ(records[2].status, ScanStatus::ok);
  EXPECT_EQ(records[3].status, ScanStatus::ok);
  for (int k = 0; k < 4; ++k)
    EXPECT_TRUE(batch::outputs_complete((dir_ / "out" / ("scan" + std::to_string(k))).string()));
}

TEST_F(Batch, ShardRunsTogetherWriteEveryScanOnce) {
  const auto all = batch::prepare_inputs(inputs_);
  std::set<std::string> done;
  for (size_t i = 0; i < 3; ++i) {
    config_.shard = {i, 3};
    for (const auto& r : batch::run_batch(batch::select_shard(all, config_.shard), test_method(),
                                          config_)) {
      EXPECT_EQ(r.status, ScanStatus::ok);
      EXPECT_TRUE(done.insert(r.input).second) << r.input << " twice";
    }
    EXPECT_TRUE(fs::is_regular_file(batch::report_path(config_)));
  }
  EXPECT_EQ(done.size(), all.size());
}

TEST_F(Batch, SameFilesAsTheSegmentPipeline) {
  const auto records = batch::run_batch(batch::prepare_inputs(inputs_), test_method(), config_);
  const Exec exec;
  const Scan scan = read_scan(inputs_[1]);
  const SegmentScanResult r = segment_scan(exec, scan, test_method(), {});
  const fs::path ref = dir_ / "ref";
  write_segment_outputs(ref.string(), scan, r.mesh, r.normals, r.seg, r.graph);
  for (const std::string& f : batch::segment_output_files())
    EXPECT_EQ(slurp(ref / f), slurp(dir_ / "out" / "scan1" / f)) << f;
}

TEST_F(Batch, CliOptionErrors) {
  const std::string out = " --out " + (dir_ / "o").string();
  struct Case { std::string args, message; };
  for (const Case& c : std::vector<Case>{
           {inputs_[0] + " --shard 2/2", "--shard: the shard index I must be below N"},
           {inputs_[0] + " --shard x", "--shard: expected I/N"},
           {inputs_[0] + " -j 0", "-j: needs at least 1"},
           {"--list " + (dir_ / "nolist.txt").string(), "cannot read the list file"},
           {inputs_[0] + " --depth 3", "--depth: only applies with --map"},
           {inputs_[0] + " --method cupec --simplify squares", "--simplify: method 'cupec' has no"},
           {inputs_[0] + " --map --depth 30", "octree: depth must be in 1..16"},
           {"", "no input scans"},
           {inputs_[0] + " --method nosuch", "--method: unknown"},
           {inputs_[0] + " " + (dir_ / "in" / "x.3D").string() + " --3dtk-frame",
            "x.3D: --3dtk-frame applies to PCD inputs"}}) {
    const CliRun r = run("batch " + c.args + out);
    EXPECT_EQ(r.status, 1) << c.args << "\n" << r.out;
    EXPECT_NE(r.out.find(c.message), std::string::npos) << c.args << "\n" << r.out;
  }
  EXPECT_FALSE(fs::exists(dir_ / "o"));
}

TEST_F(Batch, CliMatchesSegmentAndFailsAtTheEndOnABadScan) {
  if (segment_methods().empty()) GTEST_SKIP() << "no segmentation method registered yet";
  const std::string method = segment_methods().front().name;
  const fs::path bad = dir_ / "in" / "bad.pcd";
  std::ofstream(bad) << "garbage\n";
  std::ofstream list(dir_ / "list.txt");
  list << "# inputs\n" << inputs_[0] << "\n\n" << bad.string() << "\n" << inputs_[2] << "\n";
  list.close();
  const CliRun b = run("batch --list " + (dir_ / "list.txt").string() + " --method " + method +
                       " -j 2 --backend serial --out " + (dir_ / "out").string());
  EXPECT_EQ(b.status, 1) << b.out;
  EXPECT_NE(b.out.find("2 ok, 1 failed"), std::string::npos) << b.out;
  EXPECT_NE(b.out.find(bad.string()), std::string::npos) << b.out;
  const CliRun s = run("segment " + inputs_[2] + " --method " + method +
                       " --backend serial --out " + (dir_ / "seg").string());
  ASSERT_EQ(s.status, 0) << s.out;
  for (const std::string& f : batch::segment_output_files())
    EXPECT_EQ(slurp(dir_ / "seg" / f), slurp(dir_ / "out" / "scan2" / f)) << f;
  EXPECT_TRUE(hidden_entries().empty());
}

TEST_F(Batch, ThreeDtkFramePcdsGiveTheMetricScansOutputs) {
  if (segment_methods().empty()) GTEST_SKIP() << "no segmentation method registered yet";
  const std::string method = segment_methods().front().name;
  // inputs_[1] and [3] rewritten in 3DTK's frame and centimetres (x right, y up, z forward;
  // README 'Frames and units'): batch --3dtk-frame must give the metric scans' files.
  fs::create_directories(dir_ / "in3");
  std::vector<std::string> converted;
  for (int k : {1, 3}) {
    Scan s = read_scan(inputs_[k]);
    for (size_t i = 0; i < s.size(); ++i) {
      const float x = s.xyz[3 * i], y = s.xyz[3 * i + 1], z = s.xyz[3 * i + 2];
      s.xyz[3 * i] = -y * 100.0f;
      s.xyz[3 * i + 1] = z * 100.0f;
      s.xyz[3 * i + 2] = x * 100.0f;
    }
    const Eigen::Vector3d t = s.viewpoint.t;  // 1.5 m up -> (0, 150, 0) cm
    s.viewpoint.t = Eigen::Vector3d(-t.y() * 100.0, t.z() * 100.0, t.x() * 100.0);
    const fs::path p = dir_ / "in3" / ("scan" + std::to_string(k) + ".pcd");
    write_scan_pcd(p.string(), s);
    converted.push_back(p.string());
  }
  const std::string common = " --method " + method + " -j 2 --backend serial --out ";
  const CliRun b = run("batch " + converted[0] + " " + converted[1] + " --3dtk-frame" + common +
                       (dir_ / "out3").string());
  ASSERT_EQ(b.status, 0) << b.out;
  for (int k : {1, 3}) {
    const std::string stem = "scan" + std::to_string(k);
    const Scan metric = read_scan(inputs_[k]);
    const Scan labels = read_scan((dir_ / "out3" / stem / "labels.pcd").string());
    ASSERT_EQ(labels.size(), metric.size());
    for (size_t i = 0; i < 3 * metric.size(); ++i)  // metres again, not centimetres
      ASSERT_NEAR(labels.xyz[i], metric.xyz[i], 1e-5) << stem << " coordinate " << i;
    const CliRun s = run("segment " + inputs_[k] + " --method " + method +
                         " --backend serial --out " + (dir_ / "seg" / stem).string());
    ASSERT_EQ(s.status, 0) << s.out;
    const Scan expected = read_scan((dir_ / "seg" / stem / "labels.pcd").string());
    EXPECT_EQ(labels.label, expected.label) << stem;
    EXPECT_FALSE(labels.label.empty());
  }
}

}  // namespace
}  // namespace dualmap
