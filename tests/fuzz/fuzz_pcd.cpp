// libFuzzer target: PCD files in all three encodings (ascii, binary, binary_compressed: the
// header's DATA line picks the decoder), then the conversion to a Scan and label reading.
// Accepted clouds must be self-consistent and survive a write/read round trip unchanged.
#include "fuzz_checks.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  dualmap::fuzz::check_pcd(data, size);
  return 0;
}
