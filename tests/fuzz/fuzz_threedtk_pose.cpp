// libFuzzer target: 3DTK .pose files (translation in cm, Euler angles in degrees).
#include <cmath>

#include "fuzz_util.hpp"
#include "host/io/threedtk.hpp"

using namespace dualmap;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  Pose p;
  if (!fuzz::accepts([&] { p = parse_3dtk_pose(fuzz::kName, fuzz::to_bytes(data, size)); }))
    return 0;
  fuzz::require(p.t.allFinite(), "pose translation not finite");
  fuzz::require(std::abs(p.q.norm() - 1.0) < 1e-6, "pose rotation not unit");
  return 0;
}
