// Stress cases: every parameter drawn from the case's seed.
#include <cstdio>
#include <random>

#include "host/stress/stress.hpp"

namespace dualmap::stress {

std::string StressCase::describe() const {
  const char* k = kind == Kind::Empty ? "empty" : kind == Kind::NearEmpty ? "near-empty" : "normal";
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "seed %llu (%s): %d objects, noise %.1f mm, mixed %.2f, tilt [%.0f, %.0f] step "
                "%.1f, fan %.0f step %.1f, max range %.2f m, sigma_p %.1f mm",
                static_cast<unsigned long long>(seed), k, objects, scanner.noise_sigma * 1e3,
                scanner.mixed_prob, scanner.tilt_min_deg, scanner.tilt_max_deg,
                scanner.tilt_step_deg, scanner.fan_deg, scanner.step_deg, scanner.max_range,
                sigma_p * 1e3);
  return buf;
}

StressCase case_for_seed(uint64_t seed) {
  std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ull + 17);
  auto uniform = [&](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  auto pick = [&](int n) { return static_cast<int>(rng() % static_cast<uint64_t>(n)); };
  StressCase c;
  c.seed = seed;
  c.objects = 1 + pick(30);
  sim::ScannerConfig& s = c.scanner;
  s.seed = seed;
  s.noise_sigma = pick(8) == 0 ? 0.0 : uniform(0.0, 0.012);
  s.mixed_prob = pick(4) == 0 ? 0.0 : uniform(0.0, 1.0);
  s.quantization = pick(2) ? 0.001 : 0.01;
  s.bias = uniform(-0.005, 0.005);
  s.step_deg = pick(2) ? 1.0 : 2.0;
  s.fan_deg = 180.0;
  s.tilt_step_deg = pick(2) ? 1.0 : 2.0;
  const double lo = uniform(-80.0, 40.0);
  s.tilt_min_deg = lo;
  s.tilt_max_deg = std::min(90.0, lo + uniform(10.0, 80.0));
  s.max_range = pick(3) ? 32.0 : uniform(3.0, 12.0);
  const int kind = pick(20);
  if (kind == 0) {
    c.kind = StressCase::Kind::Empty;  // objects stand >= 1.2 m away: nothing within range
    s.max_range = uniform(0.05, 0.5);
  } else if (kind == 1) {
    c.kind = StressCase::Kind::NearEmpty;  // 1..3 lines of 2..5 beams
    s.fan_deg = s.step_deg * (1 + pick(4));
    s.tilt_max_deg = s.tilt_min_deg + s.tilt_step_deg * pick(3);
  }
  // Both methods get one sigma_p: three noise sigmas (the Gaussian band), at least 15 mm.
  c.sigma_p = std::max(0.015, 3.0 * s.noise_sigma + std::abs(s.bias));
  return c;
}

}  // namespace dualmap::stress
