// The bad-input table (docs/bad-inputs.md): every row is a dualmap command on a deliberately
// bad file or option, with the exit code and the message it must give. The rows below are the
// table: BadInputs.DocumentMatchesTheTable checks that docs/bad-inputs.md lists exactly what
// the program prints, and rewrites it when DUALMAP_UPDATE_DOCS=1 is set.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "cli_run.hpp"
#include "host/io/pcd.hpp"
#include "host/io/scan_io.hpp"

namespace dualmap {
namespace {

namespace fs = std::filesystem;
using testing_cli::CliRun;

struct BadInput {
  const char* group;    ///< section of the table
  const char* what;     ///< the bad input, in words
  const char* env;      ///< environment prefix ("" for none)
  const char* args;     ///< dualmap arguments, paths relative to the case folder
  int exit_code;        ///< 1: dualmap::Error; 105: CLI11's option check; 0: handled
  const char* message;  ///< substring the output must contain (its line goes in the table)
};

// clang-format off
const BadInput kRows[] = {
  {"Truncated and corrupt files", "PCD cut inside the header", "", "info cut-header.pcd", 1, "bad header line 'FIELD'"},
  {"Truncated and corrupt files", "binary PCD missing its last 100 bytes", "", "info cut-data.pcd", 1, "binary data truncated: header declares 600 points of 16 bytes, file has"},
  {"Truncated and corrupt files", "binary_compressed PCD cut after the size words", "", "info cut-lzf.pcd", 1, "binary_compressed data truncated"},
  {"Truncated and corrupt files", "binary_compressed PCD with corrupt LZF bytes", "", "info corrupt-lzf.pcd", 1, "LZF decompression failed"},
  {"Truncated and corrupt files", "ascii PCD with a word for a number", "", "info bad-number.pcd", 1, "ascii data line 2: 'abc' is not a valid F4 value for field 'y'"},
  {"Truncated and corrupt files", "ascii PCD with fewer lines than POINTS", "", "info short-ascii.pcd", 1, "ascii data has 3 points, header declares 6"},
  {"Truncated and corrupt files", "PCD with POINTS != WIDTH * HEIGHT", "", "info points-mismatch.pcd", 1, "POINTS 5 != WIDTH * HEIGHT (2 * 2)"},
  {"Truncated and corrupt files", "PCD with TYPE F SIZE 2", "", "info half-float.pcd", 1, "field 'x' has unsupported TYPE F with SIZE 2"},
  {"Truncated and corrupt files", "PCD whose VIEWPOINT quaternion is zero", "", "info zero-quaternion.pcd", 1, "VIEWPOINT quaternion is all zero"},
  {"Truncated and corrupt files", "PCD cut before its DATA line", "", "info cut-data-line.pcd", 1, "no DATA line: not a PCD file or header truncated"},
  {"Truncated and corrupt files", "random bytes named .pcd (bytes quoted as \\xNN)", "", "info garbage.pcd", 1, "garbage.pcd: bad header line"},
  {"Truncated and corrupt files", "a 100 kB token in an ascii PCD (quoted cut short)", "", "info long-token.pcd", 1, "...' is not a valid F4 value for field 'x'"},
  {"Truncated and corrupt files", ".3d line with 2 values", "", "info bad-columns.3d", 1, "line 2 has 2 values, earlier lines have 3"},
  {"Truncated and corrupt files", ".3d with text for numbers", "", "info text.3d", 1, "line 2: 'foo' is not a finite number"},
  {"Truncated and corrupt files", "empty .3d", "", "info empty.3d", 1, "holds no points"},
  {"Truncated and corrupt files", ".pose beside a .3d with 5 numbers", "", "info posed.3d", 1, "a .pose file needs 6 numbers (x y z in cm, rx ry rz in degrees), found 5"},
  {"Truncated and corrupt files", "scene JSON cut mid-way", "", "simulate --scene cut.json --out s.pcd", 1, "invalid JSON: [json.exception.parse_error.101]"},
  {"Truncated and corrupt files", "scene JSON with an unknown key", "", "simulate --scene unknown-key.json --out s.pcd", 1, "primitives[0].colour: unknown key"},
  {"Truncated and corrupt files", "pose list with a non-unit quaternion", "", "map scan.pcd scan.pcd --method cupec --poses bad-quaternion.txt --out m", 1, "line 2: quaternion is not of unit length"},
  {"Truncated and corrupt files", "pose list line with 6 numbers", "", "map scan.pcd --method cupec --poses six.txt --out m", 1, "line 1: expected 7 numbers x y z qx qy qz qw, found 6 values"},
  {"Truncated and corrupt files", "pose list with one pose for two scans", "", "map scan.pcd scan.pcd --method cupec --poses one.txt --out m", 1, "has 1 poses for 2 scans"},
  {"Truncated and corrupt files", "missing input file", "", "info missing.pcd", 1, "missing.pcd: cannot open for reading: No such file or directory"},
  {"Truncated and corrupt files", "a folder as input", "", "info folder.pcd", 1, "folder.pcd: "},
  {"Truncated and corrupt files", "unknown extension", "", "info scan.txt", 1, "unknown scan format '.txt' (supported: .pcd, .3d)"},

  {"Headers claiming billions of points", "binary PCD declaring 4e9 points", "", "info billions.pcd", 1, "binary data truncated: header declares 4000000000 points"},
  {"Headers claiming billions of points", "binary_compressed PCD declaring 4e9 points", "", "info billions-lzf.pcd", 1, "billions-lzf.pcd: binary_compressed"},
  {"Headers claiming billions of points", "ascii PCD declaring 4e9 points", "", "info billions-ascii.pcd", 1, "billions-ascii.pcd: "},
  {"Headers claiming billions of points", "PCD WIDTH beyond 32 bits", "", "info wide.pcd", 1, "WIDTH must be an integer in [0, 4294967295], got '99999999999'"},
  {"Headers claiming billions of points", "PLY mesh (scene primitive) declaring 4e9 vertices", "", "simulate --scene billions-ply.json --out s.pcd", 1, "element vertex declares 4000000000 records, more than the file's 0 data bytes can hold"},

  {"NaN / inf everywhere", "every point NaN: info", "", "info nan.pcd", 0, "bbox (m):   none (no valid point)"},
  {"NaN / inf everywhere", "every point NaN: segment", "", "segment nan.pcd --method cupec --out o", 0, "segments: 0"},
  {"NaN / inf everywhere", "every point +-inf: segment", "", "segment inf.pcd --method przybylski --out o", 0, "segments: 0"},
  {"NaN / inf everywhere", "every point +-inf: map", "", "map inf.pcd --method przybylski --out m", 0, "map: 0 planes, 0 octree leaves (0 occupied)"},
  {"NaN / inf everywhere", "NaN and inf mixed with finite coordinates: map", "", "map mixed-nan.pcd --method cupec --out m", 0, "0 planar and 0 non-planar points"},
  {"NaN / inf everywhere", "VIEWPOINT with nan", "", "info nan-viewpoint.pcd", 1, "VIEWPOINT value 'nan' is not a finite number"},
  {"NaN / inf everywhere", ".3d with inf", "", "info inf.3d", 1, "line 1: 'inf' is not a finite number"},
  {"NaN / inf everywhere", "pose list with nan", "", "map scan.pcd --method cupec --poses nan.txt --out m", 1, "line 1: 'nan' is not a finite number"},
  {"NaN / inf everywhere", "--sigma-p nan", "", "segment scan.pcd --method cupec --sigma-p nan --out o", 1, "--sigma-p: must be a number > 0 (metres)"},

  {"Zero-size grids", "PCD of 0 x 0 points: info", "", "info zero.pcd", 0, "bbox (m):   none (no valid point)"},
  {"Zero-size grids", "PCD of 0 x 0 points: segment", "", "segment zero.pcd --method cupec --out o", 1, "zero.pcd: empty grid (0 x 0 points): nothing to segment"},
  {"Zero-size grids", "PCD of 1 x 0 points: map", "", "map zero-width.pcd --method przybylski --out m", 0, "map: 0 planes, 0 octree leaves (0 occupied)"},
  {"Zero-size grids", "simulated fan of width 0", "", "simulate --scene room --fan 0 --out s.pcd", 1, "--fan: must be in (0, 360] degrees"},
  {"Zero-size grids", "simulated tilt step 0", "", "simulate --scene room --tilt-step 0 --out s.pcd", 1, "--tilt-step: must be > 0 degrees"},

  {"Invalid options", "negative sigma_p (segment)", "", "segment scan.pcd --method cupec --sigma-p -0.01 --out o", 1, "--sigma-p: must be a number > 0 (metres)"},
  {"Invalid options", "sigma_n 0", "", "segment scan.pcd --method przybylski --sigma-n 0 --out o", 1, "--sigma-n: must lie in (0, 2)"},
  {"Invalid options", "min-size 0", "", "segment scan.pcd --method cupec --min-size 0 --out o", 1, "--min-size: must be >= 1 point"},
  {"Invalid options", "negative noise (simulate)", "", "simulate --scene room --noise -1 --out s.pcd", 1, "--noise: must be in [0, 1] metres"},
  {"Invalid options", "octree resolution 0", "", "map scan.pcd --method cupec --resolution 0 --out m", 1, "octree: resolution must be a positive number of metres, got 0.000000"},
  {"Invalid options", "octree resolution -1", "", "map scan.pcd --method cupec --resolution -1 --out m", 1, "octree: resolution must be a positive number of metres, got -1.000000"},
  {"Invalid options", "octree depth 22 (> 21)", "", "map scan.pcd --method cupec --depth 22 --out m", 1, "octree: depth must be in 1..16 (OctoMap's limit), got 22"},
  {"Invalid options", "octree depth 0", "", "map scan.pcd --method cupec --depth 0 --out m", 1, "octree: depth must be in 1..16 (OctoMap's limit), got 0"},
  {"Invalid options", "unknown method", "", "segment scan.pcd --method ransac --out o", 1, "--method: unknown or not yet available method 'ransac'"},
  {"Invalid options", "unknown back-end", "", "segment scan.pcd --method cupec --backend cuda --out o", 105, "--backend: cuda not in {serial,tbb,openmp,omp,vulkan}"},
  {"Invalid options", "negative thread count", "", "segment scan.pcd --method cupec --threads -1 --out o", 105, "--threads: Value -1 not in range 0 to 1024"},
  {"Invalid options", "unknown PCD encoding", "", "simulate --scene room --encoding zip --out s.pcd", 1, "unknown PCD encoding 'zip'"},
  {"Invalid options", "unknown scene", "", "simulate --scene castle --out s.pcd", 1, "--scene: unknown scene 'castle'"},

  {"Unwritable output", "output folder below a regular file (segment)", "", "segment scan.pcd --method cupec --out scan.pcd/out", 1, "scan.pcd/out: cannot create output folder: Not a directory"},
  {"Unwritable output", "output folder below a regular file (map)", "", "map scan.pcd --method cupec --out scan.pcd/out", 1, "scan.pcd/out: cannot create output folder: Not a directory"},
  {"Unwritable output", "output file below a regular file (simulate)", "", "simulate --scene room --out scan.pcd/s.pcd", 1, "scan.pcd: cannot create output folder: Not a directory"},
  {"Unwritable output", "output folder in /proc", "", "segment scan.pcd --method cupec --out /proc/dualmap-out", 1, "/proc/dualmap-out: cannot create output folder"},

  {"Missing Vulkan device", "VK_DRIVER_FILES naming no driver, --backend vulkan", "VK_DRIVER_FILES=/nonexistent/icd.json", "segment scan.pcd --method cupec --backend vulkan --out o", 1, "vulkan: no Vulkan device found (install mesa-vulkan-drivers for lavapipe)"},
  {"Missing Vulkan device", "VK_DRIVER_FILES naming no driver, map --backend vulkan", "VK_DRIVER_FILES=/nonexistent/icd.json", "map scan.pcd --method cupec --backend vulkan --out m", 1, "vulkan: no Vulkan device found"},
};
// clang-format on

void put(const fs::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}
std::string text(const std::vector<uint8_t>& b) { return std::string(b.begin(), b.end()); }

/// A 20 x 30 scan of a floor and a wall (labels 2 and 3), 600 points.
Scan plane_scan() {
  Scan s;
  s.resize(20, 30);
  s.label.assign(s.size(), 0);
  for (int r = 0; r < 20; ++r)
    for (int c = 0; c < 30; ++c) {
      const size_t i = static_cast<size_t>(r) * 30 + c;
      const bool wall = r < 10;
      s.xyz[3 * i] = wall ? 3.0f : 1.0f + 0.05f * static_cast<float>(r);
      s.xyz[3 * i + 1] = -0.75f + 0.05f * static_cast<float>(c);
      s.xyz[3 * i + 2] = wall ? 0.1f + 0.1f * static_cast<float>(10 - r) : -1.0f;
      s.label[i] = wall ? 3 : 2;
    }
  return s;
}

const char* kAsciiHeader =
    "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH %W\nHEIGHT %H\n"
    "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS %N\nDATA %D\n";

std::string header(const std::string& w, const std::string& h, const std::string& n,
                   const std::string& data = "ascii") {
  std::string s = kAsciiHeader;
  for (auto [key, value] : {std::pair<std::string, std::string>{"%W", w}, {"%H", h}, {"%N", n}, {"%D", data}})
    s.replace(s.find(key), key.size(), value);
  return s;
}

std::string repeat(const std::string& line, int n) {
  std::string s;
  for (int i = 0; i < n; ++i) s += line;
  return s;
}

/// Writes every file the rows use into `dir`.
void make_inputs(const fs::path& dir) {
  fs::create_directories(dir);
  const Scan scan = plane_scan();
  write_scan_pcd((dir / "scan.pcd").string(), scan, PcdEncoding::binary);
  const std::string bin = text(format_pcd(pcd_from_scan(scan), PcdEncoding::binary));
  const std::string lzf = text(format_pcd(pcd_from_scan(scan), PcdEncoding::binary_compressed));
  put(dir / "cut-header.pcd", bin.substr(0, 60));
  put(dir / "cut-data-line.pcd", bin.substr(0, bin.find("DATA binary")));
  put(dir / "long-token.pcd", header("1", "1", "1") + std::string(100000, '7') + "x 2 3\n");
  put(dir / "cut-data.pcd", bin.substr(0, bin.size() - 100));
  const size_t lzf_data = lzf.find("DATA binary_compressed\n") + std::strlen("DATA binary_compressed\n");
  put(dir / "cut-lzf.pcd", lzf.substr(0, lzf_data + 8));
  std::string corrupt = lzf;
  for (size_t i = lzf_data + 8; i < corrupt.size(); i += 7) corrupt[i] = static_cast<char>(0xE0);
  put(dir / "corrupt-lzf.pcd", corrupt);
  put(dir / "bad-number.pcd", header("2", "1", "2") + "1 2 3\n1 abc 3\n");
  put(dir / "short-ascii.pcd", header("6", "1", "6") + repeat("1 2 3\n", 3));
  put(dir / "points-mismatch.pcd", header("2", "2", "5") + repeat("1 2 3\n", 5));
  std::string half = header("1", "1", "1");
  half.replace(half.find("SIZE 4 4 4"), 10, "SIZE 2 4 4");
  put(dir / "half-float.pcd", half + "1 2 3\n");
  std::string zq = header("1", "1", "1");
  zq.replace(zq.find("VIEWPOINT 0 0 0 1 0 0 0"), 23, "VIEWPOINT 0 0 0 0 0 0 0");
  put(dir / "zero-quaternion.pcd", zq + "1 2 3\n");
  std::string garbage;
  for (int i = 0; i < 4096; ++i) garbage.push_back(static_cast<char>((i * 7919 + 13) % 251));
  put(dir / "garbage.pcd", garbage);
  put(dir / "bad-columns.3d", "100 0 500\n4 5\n");
  put(dir / "text.3d", "100 0 500\nfoo bar baz\n");
  put(dir / "empty.3d", "");
  put(dir / "posed.3d", "100 0 500\n110 0 500\n");
  put(dir / "posed.pose", "1 2 3\n4 5\n");
  put(dir / "inf.3d", "inf 0 500\n");
  put(dir / "cut.json", R"({"primitives": [{"type": "box", "size": [1,)");
  put(dir / "unknown-key.json", R"({"primitives": [{"type": "box", "colour": "red"}]})");
  put(dir / "bad-quaternion.txt", "0 0 0 0 0 0 1\n1 2 3 0 0 0 2\n");
  put(dir / "six.txt", "0 0 0 0 0 1\n");
  put(dir / "one.txt", "0 0 0 0 0 0 1\n");
  put(dir / "nan.txt", "nan 0 0 0 0 0 1\n");
  fs::create_directories(dir / "folder.pcd");
  put(dir / "scan.txt", "1 2 3\n");

  std::string billions = bin;
  for (auto [from, to] : {std::pair<std::string, std::string>{"WIDTH 30", "WIDTH 4000000000"},
                          {"HEIGHT 20", "HEIGHT 1"}, {"POINTS 600", "POINTS 4000000000"}})
    billions.replace(billions.find(from), from.size(), to);
  put(dir / "billions.pcd", billions);
  std::string billions_lzf = lzf;
  for (auto [from, to] : {std::pair<std::string, std::string>{"WIDTH 30", "WIDTH 4000000000"},
                          {"HEIGHT 20", "HEIGHT 1"}, {"POINTS 600", "POINTS 4000000000"}})
    billions_lzf.replace(billions_lzf.find(from), from.size(), to);
  put(dir / "billions-lzf.pcd", billions_lzf);
  put(dir / "billions-ascii.pcd", header("4000000000", "1", "4000000000") + "1 2 3\n");
  put(dir / "wide.pcd", header("99999999999", "1", "99999999999") + "1 2 3\n");
  put(dir / "billions.ply",
      "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\n"
      "property float y\nproperty float z\nend_header\n");
  put(dir / "billions-ply.json", R"({"primitives": [{"type": "mesh", "file": "billions.ply"}]})");

  put(dir / "nan.pcd", header("20", "10", "200") + repeat("nan nan nan\n", 200));
  put(dir / "inf.pcd", header("20", "10", "200") + repeat("inf -inf inf\n", 200));
  put(dir / "mixed-nan.pcd", header("20", "10", "200") + repeat("1 nan 2\ninf 0 1\n", 100));
  std::string nv = header("1", "1", "1");
  nv.replace(nv.find("VIEWPOINT 0 0 0 1 0 0 0"), 23, "VIEWPOINT nan 0 0 1 0 0 0");
  put(dir / "nan-viewpoint.pcd", nv + "1 2 3\n");
  put(dir / "zero.pcd", header("0", "0", "0"));
  put(dir / "zero-width.pcd", header("0", "1", "0"));
}

/// The case folder of this process (the rows run in it, so messages name relative paths).
const fs::path& case_dir() {
  static const fs::path dir = [] {
    const fs::path d = fs::temp_directory_path() / ("dualmap_bad_inputs_" + std::to_string(::getpid()));
    fs::remove_all(d);
    make_inputs(d);
    return d;
  }();
  return dir;
}

CliRun run_row(const BadInput& row) {
  // Remove earlier outputs so every row starts from the same folder state.
  for (const char* out : {"o", "m", "s.pcd", "s.json"}) fs::remove_all(case_dir() / out);
  return testing_cli::run_dualmap_in(case_dir().string(), row.env, row.args);
}

/// The output line holding the row's message, trimmed ("" when absent).
std::string message_line(const std::string& out, const std::string& message) {
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);)
    if (line.find(message) != std::string::npos) {
      while (!line.empty() && (line.back() == ' ' || line.back() == '\r')) line.pop_back();
      return line;
    }
  return "";
}

class BadInputRow : public ::testing::TestWithParam<size_t> {};

TEST_P(BadInputRow, GivesItsExitCodeAndMessage) {
  const BadInput& row = kRows[GetParam()];
  const CliRun r = run_row(row);
  EXPECT_EQ(r.status, row.exit_code) << row.args << "\n" << r.out;
  EXPECT_NE(message_line(r.out, row.message), "") << row.args << "\nexpected: " << row.message
                                                 << "\ngot:\n" << r.out;
  // Nothing half-written: failed commands leave no output behind.
  if (row.exit_code != 0) {
    for (const char* out : {"o", "m", "s.pcd"}) {
      EXPECT_FALSE(fs::exists(case_dir() / out)) << row.args << " left " << out;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Table, BadInputRow, ::testing::Range<size_t>(0, std::size(kRows)));

std::string escape_cell(std::string s) {
  for (size_t p = 0; (p = s.find('|', p)) != std::string::npos; p += 2) s.replace(p, 1, "\\|");
  return s;
}

/// The Markdown table docs/bad-inputs.md holds between its markers.
std::string table_markdown() {
  std::string md, group;
  for (const BadInput& row : kRows) {
    if (group != row.group) {
      group = row.group;
      md += "\n### " + group + "\n\n| bad input | command | exit | output |\n|---|---|---|---|\n";
    }
    const CliRun r = run_row(row);
    std::string cmd = std::string(row.env) + (row.env[0] ? " " : "") + "dualmap " + row.args;
    md += "| " + escape_cell(row.what) + " | `" + escape_cell(cmd) + "` | " + std::to_string(r.status) +
          " | `" + escape_cell(message_line(r.out, row.message)) + "` |\n";
  }
  return md;
}

constexpr const char* kBegin = "<!-- table generated by test_bad_inputs: begin -->";
constexpr const char* kEnd = "<!-- table generated by test_bad_inputs: end -->";

TEST(BadInputs, DocumentMatchesTheTable) {
  const fs::path doc = fs::path(DUALMAP_SOURCE_DIR) / "docs" / "bad-inputs.md";
  std::ifstream in(doc);
  ASSERT_TRUE(in) << doc;
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  const size_t b = text.find(kBegin), e = text.find(kEnd);
  ASSERT_NE(b, std::string::npos) << "marker missing in " << doc;
  ASSERT_NE(e, std::string::npos) << "marker missing in " << doc;
  const std::string table = table_markdown();
  const std::string have = text.substr(b + std::strlen(kBegin), e - b - std::strlen(kBegin));
  const char* update = std::getenv("DUALMAP_UPDATE_DOCS");
  if (update && std::string(update) == "1") {
    std::ofstream(doc) << text.substr(0, b + std::strlen(kBegin)) << table << "\n" << text.substr(e);
    return;
  }
  EXPECT_EQ(have, table + "\n") << "docs/bad-inputs.md is stale: regenerate it with\n"
                                   "  DUALMAP_UPDATE_DOCS=1 build/tests/test_bad_inputs "
                                   "--gtest_filter=BadInputs.*";
}

}  // namespace
}  // namespace dualmap
