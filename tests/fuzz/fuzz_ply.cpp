// libFuzzer target: PLY meshes and point sets (ascii, binary little- and big-endian).
// Accepted meshes must index only existing vertices and survive a write/read round trip.
#include "fuzz_util.hpp"
#include "host/io/ply.hpp"

using namespace dualmap;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  PlyMesh m;
  if (!fuzz::accepts([&] { m = parse_ply(fuzz::kName, fuzz::to_bytes(data, size)); })) return 0;
  fuzz::require(m.vertices.size() % 3 == 0 && m.faces.size() % 3 == 0, "array sizes");
  fuzz::require(m.colours.empty() || m.colours.size() == m.vertices.size(), "colour size");
  fuzz::require(m.face_segment.empty() || m.face_segment.size() == m.face_count(), "segments");
  for (uint32_t f : m.faces) fuzz::require(f < m.vertex_count(), "face index out of range");
  for (PlyEncoding e : {PlyEncoding::ascii, PlyEncoding::binary_little_endian}) {
    const PlyMesh back = parse_ply("roundtrip", format_ply(m, e));
    fuzz::require(back.faces == m.faces && back.face_segment == m.face_segment &&
                      back.colours == m.colours && back.vertices.size() == m.vertices.size(),
                  "round trip");
  }
  return 0;
}
