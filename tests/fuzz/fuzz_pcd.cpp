// libFuzzer target: PCD files in all three encodings (ascii, binary, binary_compressed: the
// header's DATA line picks the decoder), then the conversion to a Scan and label reading.
// Accepted clouds must be self-consistent and survive a write/read round trip unchanged.
#include <cstring>

#include "fuzz_util.hpp"
#include "host/io/pcd.hpp"

using namespace dualmap;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  PcdCloud cloud;
  if (!fuzz::accepts([&] { cloud = parse_pcd(fuzz::kName, fuzz::to_bytes(data, size)); }))
    return 0;
  fuzz::require(cloud.data.size() == cloud.points() * cloud.point_bytes(), "data size");
  Scan scan;
  if (fuzz::accepts([&] { scan = scan_from_pcd(cloud, fuzz::kName); }))
    fuzz::require(scan.xyz.size() == 3 * scan.size(), "scan xyz size");
  if (cloud.fields.size() > 0 && cloud.fields[0].count == 1)
    fuzz::accepts([&] { read_label_field(cloud, cloud.fields[0].name, fuzz::kName); });
  // Binary encodings round-trip the data bytes exactly (ascii too, except NaN payloads).
  for (PcdEncoding e : {PcdEncoding::binary, PcdEncoding::binary_compressed}) {
    const PcdCloud back = parse_pcd("roundtrip", format_pcd(cloud, e));
    fuzz::require(back.width == cloud.width && back.height == cloud.height, "round trip size");
    fuzz::require(back.data == cloud.data, "round trip data");
  }
  const PcdCloud ascii = parse_pcd("roundtrip", format_pcd(cloud, PcdEncoding::ascii));
  fuzz::require(ascii.data.size() == cloud.data.size(), "ascii round trip size");
  return 0;
}
