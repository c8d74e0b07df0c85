// libFuzzer target: PLY meshes and point sets (ascii, binary little- and big-endian).
// Accepted meshes must index only existing vertices and survive a write/read round trip.
#include "fuzz_checks.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  dualmap::fuzz::check_ply(data, size);
  return 0;
}
