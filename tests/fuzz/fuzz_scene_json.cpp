// libFuzzer target: the simulator's JSON scene format, then triangulation of scenes whose
// sizes are modest (huge radii at a fine chord tolerance are legitimately huge meshes; mesh
// primitives would read arbitrary files) with a coarse chord tolerance.
#include "fuzz_checks.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  dualmap::fuzz::check_scene_json(data, size);
  return 0;
}
