// libFuzzer target: pose lists (dualmap map --poses): "x y z qx qy qz qw" per line.
#include "fuzz_checks.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  dualmap::fuzz::check_pose_list(data, size);
  return 0;
}
