// libFuzzer target: pose lists (dualmap map --poses): "x y z qx qy qz qw" per line.
#include <cmath>

#include "fuzz_util.hpp"
#include "host/io/pose_list.hpp"

using namespace dualmap;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::vector<Pose> poses;
  if (!fuzz::accepts([&] { poses = parse_pose_list(fuzz::kName, fuzz::to_bytes(data, size)); }))
    return 0;
  for (const Pose& p : poses) {
    fuzz::require(p.t.allFinite(), "pose translation not finite");
    fuzz::require(std::abs(p.q.norm() - 1.0) < 1e-6, "pose rotation not unit");
  }
  return 0;
}
