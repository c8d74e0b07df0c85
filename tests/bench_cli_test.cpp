// dualmap bench: the comparison (compare_outputs), sizes, the bar chart and its font, and the
// CLI on a small size (table, JSON, PNG that decodes, a perturbed back-end caught as a
// mismatch with a non-zero exit, bad options).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_run.hpp"
#include "host/bench/bench_stages.hpp"
#include "host/bench/run_bench.hpp"
#include "host/core/error.hpp"
#include "host/io/png.hpp"
#include "host/plot/bar_chart.hpp"
#include "host/plot/bitmap_font.hpp"

namespace dualmap {
namespace {

namespace fs = std::filesystem;
using bench::StageOutput;
using testing_cli::CliRun;
constexpr auto run = testing_cli::run_dualmap;

TEST(BenchCompare, FloatsWithinToleranceIntsExactly) {
  const float nan = std::nanf("");
  const StageOutput ref{{{1.0f, nan, 3.0f}}, {{4, 5}}};
  EXPECT_EQ(bench::compare_outputs(ref, ref, 0.0f), "");
  StageOutput near = ref;
  near.floats[0][2] = 3.00005f;
  EXPECT_NE(bench::compare_outputs(ref, near, 0.0f), "");
  EXPECT_EQ(bench::compare_outputs(ref, near, 1e-4f), "");
  StageOutput nan_moved = ref;
  nan_moved.floats[0][1] = 2.0f;
  EXPECT_NE(bench::compare_outputs(ref, nan_moved, 1.0f).find("floats[0][1]"), std::string::npos);
  StageOutput other_int = ref;
  other_int.ints[0][1] = 6;
  EXPECT_NE(bench::compare_outputs(ref, other_int, 1.0f).find("ints[0][1]: 6 != serial 5"),
            std::string::npos);
  StageOutput shorter = ref;
  shorter.ints[0].pop_back();
  EXPECT_NE(bench::compare_outputs(ref, shorter, 0.0f), "");
}

TEST(BenchSizes, ParseAndReject) {
  const auto s = bench::parse_sizes("181x361,20x40");
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].rows, 181);
  EXPECT_EQ(s[1].name(), "20x40");
  for (const char* bad : {"", "181", "x361", "1x10", "10x0", "10x10y", "181x361,", "-5x10"})
    EXPECT_THROW(bench::parse_sizes(bad), Error) << bad;
}

TEST(BarChart, BarsInSeriesColoursAndFontGlyphs) {
  plot::BarChart c;
  c.title = "t";
  c.y_label = "y";
  c.series = {"a", "b", "c"};
  c.panels.push_back({"p", {"one", "two words"}, {{1.0, 2.0}, {0.5, 4.0}, {NAN, NAN}}});
  c.reference = 1.0;
  const plot::Canvas cv = plot::render_bar_chart(c);
  auto count = [&](plot::Rgb col) {
    size_t n = 0;
    for (size_t i = 0; i < cv.image().rgb.size(); i += 3)
      n += cv.image().rgb[i] == col.r && cv.image().rgb[i + 1] == col.g && cv.image().rgb[i + 2] == col.b;
    return n;
  };
  const size_t legend = 18 * 18;  // each series' legend swatch
  EXPECT_GT(count(plot::series_colour(0)), legend + 100);
  EXPECT_GT(count(plot::series_colour(1)), count(plot::series_colour(0)));  // 0.5 + 4 > 1 + 2
  EXPECT_EQ(count(plot::series_colour(2)), legend);  // no bar for NaN
  c.panels[0].values[1].pop_back();
  EXPECT_THROW(plot::render_bar_chart(c), Error);
  EXPECT_EQ(plot::nice_step(10, 5), 2.0);
  EXPECT_EQ(plot::nice_step(0.9, 5), 0.2);
  // Glyphs: a blank space, ink in letters, '?' for anything outside ASCII 32..126.
  for (int r = 0; r < plot::kGlyphHeight; ++r) EXPECT_EQ(plot::glyph_rows(' ')[r], 0);
  int ink = 0;
  for (int r = 0; r < plot::kGlyphHeight; ++r) ink += plot::glyph_rows('A')[r] != 0;
  EXPECT_GE(ink, 6);
  EXPECT_EQ(plot::glyph_rows('\x01'), plot::glyph_rows('?'));
}

class BenchCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("dualmap_bench_cli_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(BenchCli, TableJsonAndPlotOnASmallScan) {
  const fs::path js = dir_ / "b.json", png = dir_ / "b.png";
  const CliRun r = run("bench --sizes 24x48 --repetitions 2 --backend tbb --backend openmp --json " +
                       js.string() + " --plot " + png.string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("median ms"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("MISMATCH"), std::string::npos) << r.out;
  for (const auto& st : bench::bench_stages())
    EXPECT_NE(r.out.find("24x48      " + st.name), std::string::npos) << st.name << "\n" << r.out;
  std::ifstream in(js);
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["mismatches"], 0);
  EXPECT_EQ(j["repetitions"], 2);
  ASSERT_EQ(j["rows"].size(), bench::bench_stages().size() * 3);  // serial, tbb, openmp
  for (const auto& row : j["rows"]) {
    EXPECT_TRUE(row["ran"].get<bool>()) << row.dump();
    EXPECT_TRUE(row["matches_serial"].get<bool>()) << row.dump();
    EXPECT_GT(row["median_ms"].get<double>(), 0.0) << row.dump();
    EXPECT_EQ(row["points"], 24 * 48);
    if (row["backend"] == "serial") {
      EXPECT_DOUBLE_EQ(row["vs_serial"].get<double>(), 1.0);
    }
  }
  const PngImage img = read_png(png.string());
  EXPECT_GT(img.width, 600);
  EXPECT_GT(img.height, 300);
}

TEST_F(BenchCli, PerturbedBackEndIsAMismatchAndFails) {
  const fs::path js = dir_ / "m.json";
  const CliRun r = run("bench --sizes 24x48 --repetitions 1 --kernels --backend tbb "
                       "--perturb-for-test tbb --json " + js.string());
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("MISMATCH"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("results differ from the serial back-end"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("segment cupec"), std::string::npos) << "--kernels runs kernels only";
  std::ifstream in(js);
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["mismatches"].get<size_t>(), 6u);  // every kernel of the tbb column
}

TEST_F(BenchCli, BadOptions) {
  struct Case { std::string args, message; };
  for (const Case& c : std::vector<Case>{{"--sizes 181", "--sizes: expected ROWSxCOLS"},
                                         {"--sizes 0x10", "--sizes: expected ROWSxCOLS"},
                                         {"--repetitions 0", "--repetitions: must be at least 1"},
                                         {"--backend cuda", "--backend"},
                                         {"--threads -1", "--threads"}}) {
    const CliRun r = run("bench " + c.args);
    EXPECT_NE(r.status, 0) << c.args << "\n" << r.out;
    EXPECT_NE(r.out.find(c.message), std::string::npos) << c.args << "\n" << r.out;
  }
}

}  // namespace
}  // namespace dualmap
