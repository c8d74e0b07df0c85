// libFuzzer target: 3DTK .pose files (translation in cm, Euler angles in degrees).
#include "fuzz_checks.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  dualmap::fuzz::check_threedtk_pose(data, size);
  return 0;
}
