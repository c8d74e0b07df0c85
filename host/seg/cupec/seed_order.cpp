#include "host/seg/cupec/seed_order.hpp"

#include <cstring>
#include <utility>

#include "kernels/cpu_clones.hpp"

namespace dualmap::cupec {
namespace {

/// draws[j] = SplitMix64{seed}.below(m - j) of the generator's (j + 1)-th output, j < count,
/// m - j < 2^32. The j-th state is seed + (j + 1) * gamma, so the draws are independent of
/// each other; the 64 x 32-bit high product is formed from two 32 x 32 -> 64 products
/// (z * i = z_hi * i * 2^32 + z_lo * i; the sum z_hi * i + (z_lo * i >> 32) < 2^64), which
/// GCC vectorizes. Integer operations only: every clone gives the same draws.
DUALMAP_CPU_CLONES
void make_draws(uint64_t seed, uint64_t m, size_t count, uint32_t* __restrict draws) {
  for (size_t j = 0; j < count; ++j) {
    uint64_t z = seed + (static_cast<uint64_t>(j) + 1) * 0x9E3779B97F4A7C15ull;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    const uint64_t i = m - j;
    const uint64_t hi = (z >> 32) * i, lo = (z & 0xFFFFFFFFull) * i;
    draws[j] = static_cast<uint32_t>((hi + (lo >> 32)) >> 32);
  }
}

}  // namespace

void seed_order(const uint8_t* usable, size_t n, uint64_t seed, std::vector<int32_t>& order,
                std::vector<uint32_t>& draws) {
  // The usable vertices, ascending, eight flags at a time: scans have long runs of usable and
  // of unusable vertices (a word of eight 1 bytes or of zeros). A mixed word, without a
  // branch: each vertex is written, the count moves past the usable ones.
  order.resize(n);
  int32_t* out = order.data();
  size_t m = 0, v = 0;
  constexpr uint64_t kAllOne = 0x0101010101010101ull;
  for (; v + 8 <= n; v += 8) {
    uint64_t w;
    std::memcpy(&w, usable + v, 8);
    if (w == kAllOne) {
      for (size_t k = 0; k < 8; ++k) out[m + k] = static_cast<int32_t>(v + k);
      m += 8;
    } else if (w != 0) {
      for (size_t k = 0; k < 8; ++k) {
        out[m] = static_cast<int32_t>(v + k);
        m += usable[v + k] != 0;
      }
    }
  }
  for (; v < n; ++v) {
    out[m] = static_cast<int32_t>(v);
    m += usable[v] != 0;
  }
  order.resize(m);
  if (m < 2) return;
  const size_t count = m - 1;  // i = m .. 2
  draws.resize(count);
  make_draws(seed, m, count, draws.data());
  // Fisher-Yates from the back (a prefetch of the slot a later swap reads did not help).
  const uint32_t* d = draws.data();
  for (size_t j = 0; j < count; ++j) std::swap(out[m - 1 - j], out[d[j]]);
}

}  // namespace dualmap::cupec
