// libFuzzer target: 3DTK .3d point files, with the tilt-unit grid recovery on and off.
#include "fuzz_checks.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  dualmap::fuzz::check_threedtk(data, size);
  return 0;
}
