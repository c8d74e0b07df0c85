// tools/compare_methods.sh on one scene: the markdown table it prints parses, holds one row per
// method, and its numbers are those `dualmap eval --json` gives for the files it wrote.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "cli_run.hpp"

namespace dualmap {
namespace {

std::vector<std::string> cells(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  std::getline(ss, cell, '|');  // before the first bar
  while (std::getline(ss, cell, '|')) {
    const size_t a = cell.find_first_not_of(' '), b = cell.find_last_not_of(' ');
    out.push_back(a == std::string::npos ? "" : cell.substr(a, b - a + 1));
  }
  return out;
}

TEST(CompareMethods, OfficeTableParsesAndMatchesEval) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / "dualmap_compare_methods_test";
  std::filesystem::remove_all(dir);
  const std::string cmd = "bash " + std::string(DUALMAP_SOURCE_DIR) +
                          "/tools/compare_methods.sh --scenes office --out " + dir.string() +
                          " --dualmap " + DUALMAP_BINARY + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string text;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) text.append(buf, n);
  ASSERT_EQ(pclose(p), 0) << text;

  std::stringstream lines(text);
  std::string line;
  std::vector<std::vector<std::string>> rows;
  while (std::getline(lines, line))
    if (!line.empty() && line[0] == '|') rows.push_back(cells(line));
  ASSERT_EQ(rows.size(), 4u) << text;  // header, rule, cupec, przybylski
  const std::vector<std::string>& head = rows[0];
  ASSERT_EQ(head.size(), 11u) << text;
  EXPECT_EQ(head[3], "correct");
  for (size_t r = 2; r < 4; ++r) {
    const std::vector<std::string>& row = rows[r];
    ASSERT_EQ(row.size(), 11u) << text;
    EXPECT_EQ(row[0], "office");
    EXPECT_EQ(row[1], r == 2 ? "cupec" : "przybylski");
    for (size_t c = 2; c < 11; ++c) {
      char* end = nullptr;
      std::strtod(row[c].c_str(), &end);
      EXPECT_TRUE(!row[c].empty() && *end == '\0') << "cell '" << row[c] << "' of row " << r;
    }
    // The row holds what eval reports for the labels the script wrote.
    const std::string pred = (dir / ("office-" + row[1]) / "labels.pcd").string();
    const auto ev = testing_cli::run_dualmap("eval --gt " + (dir / "office.pcd").string() +
                                             " --pred " + pred + " --min-size 100 --json");
    ASSERT_EQ(ev.status, 0) << ev.out;
    const nlohmann::json j = nlohmann::json::parse(ev.out);
    EXPECT_EQ(std::stoi(row[2]), j["gt_regions"].get<int>());
    EXPECT_EQ(std::stoi(row[3]), j["correct"].get<int>());
    EXPECT_EQ(std::stoi(row[6]), j["missed"].get<int>());
    EXPECT_NEAR(std::stod(row[9]), j["boundary_error"].get<double>(), 1e-4);
    EXPECT_GT(std::stod(row[10]), 0.0);  // a time was found in the segment log
  }
  // Przybylski & Putz's bar on office: >= 90 % correct detections.
  EXPECT_GE(std::stod(rows[3][3]), 0.9 * std::stod(rows[3][2]));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace dualmap
