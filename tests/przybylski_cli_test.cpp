// `dualmap segment --method przybylski`: the printed summary's triangle counts agree with the
// planes.ply it writes (planar faces carry their segment id, seam faces segment 0).
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>
#include <string>

#include "cli_run.hpp"
#include "host/io/ply.hpp"

namespace dualmap {
namespace {

TEST(PrzybylskiCli, SummaryCountsThePlanarAndSeamTrianglesOfPlanesPly) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / "dualmap_przybylski_cli";
  std::filesystem::remove_all(dir);
  for (const char* mode : {"polygon", "squares"}) {
    const std::filesystem::path out = dir / mode;
    const testing_cli::CliRun r = testing_cli::run_dualmap(
        std::string("segment --scene room --method przybylski --simplify ") + mode + " --out " +
        out.string());
    ASSERT_EQ(r.status, 0) << r.out;
    std::smatch m;
    ASSERT_TRUE(std::regex_search(
        r.out, m, std::regex(R"(planar triangles: (\d+) -> (\d+) \(--simplify \w+\), seam triangles: (\d+))")))
        << r.out;
    const PlyMesh ply = read_ply((out / "planes.ply").string());
    size_t planar = 0, seams = 0;
    for (int32_t s : ply.face_segment) (s == 0 ? seams : planar) += 1;
    EXPECT_EQ(std::stoul(m[2].str()), planar) << mode;
    EXPECT_EQ(std::stoul(m[3].str()), seams) << mode;
    EXPECT_GT(seams, 0u) << mode;
    EXPECT_LT(planar, std::stoul(m[1].str())) << mode;
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace dualmap
