// libFuzzer target: 3DTK .3d point files, with the tilt-unit grid recovery on and off.
#include <cmath>

#include "fuzz_util.hpp"
#include "host/io/threedtk.hpp"

using namespace dualmap;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::vector<uint8_t> bytes = fuzz::to_bytes(data, size);
  for (bool organize : {true, false}) {
    ThreeDtkOptions o;
    o.organize = organize;
    Scan s;
    if (!fuzz::accepts([&] { s = parse_3dtk(fuzz::kName, bytes, o); })) return 0;
    fuzz::require(s.rows >= 1 && s.cols >= 1, "empty grid accepted");
    fuzz::require(s.xyz.size() == 3 * s.size() && s.range.size() == s.size(), "field sizes");
    if (!s.beams.tilt_angle.empty())
      fuzz::require(s.beams.tilt_angle.size() == static_cast<size_t>(s.rows) &&
                        s.beams.beam_angle.size() == static_cast<size_t>(s.cols),
                    "beam geometry size");
    for (float r : s.range) fuzz::require(std::isnan(r) || (r >= 0 && std::isfinite(r)), "range");
  }
  return 0;
}
