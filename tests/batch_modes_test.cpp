// dualmap batch beyond plain segmentation: stopping (a stop flag in process, SIGINT sent to a
// child `dualmap batch`), --map (byte-identical to `dualmap map`), Przybylski's stages 6-7
// (planes.ply byte-identical to `dualmap segment --simplify`), --resume in map mode.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "cli_run.hpp"
#include "host/batch/batch_inputs.hpp"
#include "host/batch/run_batch.hpp"
#include "host/core/plane.hpp"
#include "host/core/scan.hpp"
#include "host/io/scan_io.hpp"
#include "host/pipeline/map_scan.hpp"

namespace dualmap {
namespace {

namespace fs = std::filesystem;
using batch::ScanStatus;
using testing_cli::CliRun;
constexpr auto run = testing_cli::run_dualmap;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

std::vector<std::string> hidden_entries(const fs::path& dir) {
  std::vector<std::string> h;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().filename().string()[0] == '.') h.push_back(e.path().string());
  return h;
}

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

// A 20 x 30 scan: floor z = 0 (rows < 8) and a wall at x = 3.
Scan floor_and_wall() {
  Scan s;
  s.resize(20, 30);
  s.viewpoint.t = Eigen::Vector3d(0, 0, 1.5);
  for (int r = 0; r < 20; ++r)
    for (int c = 0; c < 30; ++c) {
      const size_t i = static_cast<size_t>(r) * 30 + c;
      const bool wall = r >= 8;
      s.xyz[3 * i] = wall ? 3.0f : 1.0f + 0.1f * r;
      s.xyz[3 * i + 1] = -1.0f + 0.05f * c;
      s.xyz[3 * i + 2] = wall ? 0.05f * (r - 7) : 0.0f;
    }
  return s;
}

// Test method: floor = segment 1, wall = segment 2; raises g_stop on its g_stop_at-th call.
std::atomic<bool> g_stop{false};
std::atomic<int> g_calls{0};
int g_stop_at = -1;
Segmentation stopping_method(const Exec&, const Scan& scan, const Mesh&, const Normals&,
                             const SegmentOptions&) {
  if (++g_calls == g_stop_at) g_stop.store(true);
  Segmentation seg;
  seg.label.assign(scan.size(), 0);
  PlaneMoments m[2];
  for (size_t i = 0; i < scan.size(); ++i) {
    const int k = scan.xyz[3 * i + 2] == 0.0f ? 1 : 2;
    seg.label[i] = k;
    m[k - 1].add(scan.point(i).cast<double>());
  }
  for (const PlaneMoments& pm : m)
    seg.planes.push_back(fit_plane(pm, scan.viewpoint.t - pm.centroid()).plane);
  return seg;
}
const SegmentMethod& stopping() {
  static const SegmentMethod m{"stopping_test", "test only", &stopping_method, false};
  return m;
}

class BatchModes : public ::testing::Test {
 protected:
  // One simulated 181 x 361 office scan for the CLI tests, made once.
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("dualmap_batch_modes_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
    office_ = root_ / "office.pcd";
    const CliRun r = run("simulate --scene office --seed 3 --out " + office_.string());
    ASSERT_EQ(r.status, 0) << r.out;
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }
  void SetUp() override {
    dir_ = root_ / ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::create_directories(dir_ / "in");
    for (int k = 0; k < 6; ++k) {
      const fs::path p = dir_ / "in" / ("scan" + std::to_string(k) + ".pcd");
      write_scan_pcd(p.string(), floor_and_wall());
      inputs_.push_back(p.string());
    }
    config_.out_dir = (dir_ / "out").string();
    config_.progress = nullptr;
    g_stop = false;
    g_calls = 0;
    g_stop_at = -1;
  }
  static fs::path root_, office_;
  fs::path dir_;
  std::vector<std::string> inputs_;
  batch::BatchConfig config_;
};
fs::path BatchModes::root_, BatchModes::office_;

TEST_F(BatchModes, StopFlagEndsTheBatchCleanly) {
  g_stop_at = 2;  // raised while the second scan is being segmented
  config_.jobs = 1;
  config_.stop = &g_stop;
  config_.stop_reason = [] { return std::string("SIGTERM"); };
  const auto records = batch::run_batch(batch::prepare_inputs(inputs_), stopping(), config_);
  ASSERT_EQ(records.size(), 6u);
  EXPECT_EQ(records[0].status, ScanStatus::ok);
  EXPECT_TRUE(batch::outputs_complete(records[0].output));
  for (size_t k = 1; k < 6; ++k) {
    EXPECT_EQ(records[k].status, ScanStatus::interrupted) << k;
    EXPECT_FALSE(fs::exists(records[k].output)) << records[k].output;
    EXPECT_EQ(records[k].input, inputs_[k]);
  }
  EXPECT_EQ(g_calls.load(), 2) << "no scan is started after the stop";
  EXPECT_TRUE(hidden_entries(dir_ / "out").empty());
  const nlohmann::json j = read_json(dir_ / "out" / "batch.json");
  EXPECT_EQ(j["interrupted"], true);
  EXPECT_EQ(j["interrupted_by"], "SIGTERM");
  EXPECT_EQ(j["totals"]["ok"], 1);
  EXPECT_EQ(j["totals"]["interrupted"], 5);
  // --resume finishes the rest.
  g_stop = false;
  config_.resume = true;
  const auto again = batch::run_batch(batch::prepare_inputs(inputs_), stopping(), config_);
  EXPECT_EQ(again[0].status, ScanStatus::skipped);
  for (size_t k = 1; k < 6; ++k) EXPECT_EQ(again[k].status, ScanStatus::ok) << k;
  EXPECT_EQ(read_json(dir_ / "out" / "batch.json")["interrupted"], false);
}

TEST_F(BatchModes, MapModeWritesDualMapsAndResumes) {
  config_.jobs = 2;
  config_.map = true;
  const auto all = batch::prepare_inputs(inputs_);
  for (const auto& r : batch::run_batch(all, stopping(), config_)) {
    EXPECT_EQ(r.status, ScanStatus::ok) << r.error;
    EXPECT_EQ(r.segments, 2);
    EXPECT_TRUE(batch::outputs_complete(r.output, dual_map_files())) << r.output;
    EXPECT_FALSE(batch::outputs_complete(r.output)) << "no segment files in map mode";
  }
  EXPECT_EQ(read_json(dir_ / "out" / "batch.json")["mode"], "map");
  fs::remove(dir_ / "out" / "scan4" / "map.png");
  config_.resume = true;
  const auto again = batch::run_batch(all, stopping(), config_);
  for (size_t k = 0; k < 6; ++k)
    EXPECT_EQ(again[k].status, k == 4 ? ScanStatus::ok : ScanStatus::skipped) << k;
}

// SIGINT to a running `dualmap batch`: it stops taking scans, leaves no temporary, says so in
// batch.json and exits 1; the scans it finished are complete.
TEST_F(BatchModes, SigintToTheProcess) {
  fs::create_directories(dir_ / "many");
  for (int k = 0; k < 40; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "s%d.pcd", 100 + k);
    fs::create_symlink(office_, dir_ / "many" / name);
  }
  const fs::path out = dir_ / "sigout", log = dir_ / "log.txt";
  const std::string cmd = std::string(DUALMAP_BINARY) + " batch " + (dir_ / "many").string() +
                          "/*.pcd --method cupec -j 1 --backend serial --out " + out.string() +
                          " > " + log.string() + " 2>&1";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    setpgid(0, 0);
    execl("/bin/sh", "sh", "-c", ("exec " + cmd).c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // Wait until the first scan is written, then interrupt.
  const auto t0 = std::chrono::steady_clock::now();
  while (!fs::exists(out / "s100") && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60))
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_TRUE(fs::exists(out / "s100")) << slurp(log);
  ASSERT_EQ(kill(pid, SIGINT), 0);
  int st = 0;
  ASSERT_EQ(waitpid(pid, &st, 0), pid);
  const std::string text = slurp(log);
  ASSERT_TRUE(WIFEXITED(st)) << "killed by the signal instead of stopping cleanly\n" << text;
  EXPECT_EQ(WEXITSTATUS(st), 1) << text;
  EXPECT_NE(text.find("interrupted by SIGINT"), std::string::npos) << text;
  EXPECT_TRUE(hidden_entries(out).empty());
  const nlohmann::json j = read_json(out / "batch.json");
  EXPECT_EQ(j["interrupted"], true);
  EXPECT_EQ(j["interrupted_by"], "SIGINT");
  const int ok = j["totals"]["ok"];
  EXPECT_GE(ok, 1);
  EXPECT_LT(ok, 40);
  EXPECT_EQ(ok + j["totals"]["interrupted"].get<int>(), 40);
  for (const auto& s : j["scans"]) {
    const bool done = s["status"] == "ok";
    EXPECT_EQ(done, batch::outputs_complete(s["output"].get<std::string>())) << s.dump();
    if (!done) {
      EXPECT_FALSE(fs::exists(s["output"].get<std::string>()));
    }
  }
}

TEST_F(BatchModes, MapAndPlanesMatchTheSingleScanCommands) {
  const std::string in = office_.string();
  CliRun r = run("batch " + in + " --map --method cupec -j 1 --out " + (dir_ / "bm").string());
  ASSERT_EQ(r.status, 0) << r.out;
  r = run("map " + in + " --method cupec --out " + (dir_ / "m").string());
  ASSERT_EQ(r.status, 0) << r.out;
  for (const std::string& f : dual_map_files()) {
    EXPECT_FALSE(slurp(dir_ / "m" / f).empty()) << f;
    EXPECT_EQ(slurp(dir_ / "m" / f), slurp(dir_ / "bm" / "office" / f)) << f;
  }
  r = run("batch " + in + " --method przybylski --simplify squares --sigma-p 0.03 -j 1 --out " +
          (dir_ / "bp").string());
  ASSERT_EQ(r.status, 0) << r.out;
  r = run("segment " + in + " --method przybylski --simplify squares --sigma-p 0.03 --out " +
          (dir_ / "p").string());
  ASSERT_EQ(r.status, 0) << r.out;
  for (const char* f : {"labels.pcd", "surfels.json", "segments.ply", "segments.png", "planes.ply"}) {
    EXPECT_FALSE(slurp(dir_ / "p" / f).empty()) << f;
    EXPECT_EQ(slurp(dir_ / "p" / f), slurp(dir_ / "bp" / "office" / f)) << f;
  }
  // The options reach the method: another sigma gives other labels.
  r = run("batch " + in + " --method przybylski --sigma-p 0.1 -j 1 --out " + (dir_ / "bq").string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(slurp(dir_ / "bp" / "office" / "labels.pcd"), slurp(dir_ / "bq" / "office" / "labels.pcd"));
}

}  // namespace
}  // namespace dualmap
