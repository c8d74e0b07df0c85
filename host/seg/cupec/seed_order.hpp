#pragma once
// Alg. 1 line 5's seed order: a seeded random permutation of the usable vertices.

#include <cstddef>
#include <cstdint>
#include <vector>

namespace dualmap::cupec {

/// splitmix64: a tiny generator whose sequence is fixed by its seed on every platform (the
/// standard library's distributions are not).
struct SplitMix64 {
  uint64_t x;
  uint64_t next() {
    uint64_t z = (x += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  /// Uniform in [0, n) (n > 0), by Lemire's multiply-shift (bias < n / 2^64).
  uint64_t below(uint64_t n) { return static_cast<uint64_t>((static_cast<__uint128_t>(next()) * n) >> 64); }
};

/// order <- the vertices v < n with usable[v] != 0, ascending, shuffled by Fisher-Yates from
/// the back (for i = m .. 2: swap order[i - 1] and order[SplitMix64{seed}.below(i)], m the
/// count). The generator's draws do not depend on the data, so they are made first, several
/// at a time, into `draws` (scratch, resized), then the swaps. n must be < 2^31.
void seed_order(const uint8_t* usable, size_t n, uint64_t seed, std::vector<int32_t>& order,
                std::vector<uint32_t>& draws);

}  // namespace dualmap::cupec
