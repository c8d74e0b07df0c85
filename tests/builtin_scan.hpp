#pragma once
// The simulator's built-in scenes as scans, for tests that need a realistic scan rather than
// an analytic one (Cupec's quality, speed and growth tests).
#include <cstdint>
#include <string>

#include "host/core/scan.hpp"
#include "host/sim/builtin_scenes.hpp"
#include "host/sim/ray_scene.hpp"
#include "host/sim/scanner.hpp"
#include "host/sim/scene.hpp"
#include "kernels/backend.hpp"

namespace dualmap::testutil {

/// The built-in scene `name` (scene seed `seed`) scanned with the simulator's default SICK LMS
/// 200 set-up (noise_sigma = 5 mm) and scan seed `seed`, on exec's back-end.
inline Scan simulate_builtin(const std::string& name, uint64_t seed = 1, const Exec& exec = {}) {
  const sim::SceneDesc desc = sim::builtin_scene(name, seed);
  sim::ScannerConfig cfg;
  cfg.seed = seed;
  const sim::RayScene rays(sim::triangulate_scene(desc));
  return sim::simulate_scan(rays, cfg, sim::sensor_pose(desc.sensor.position, desc.sensor.yaw_deg),
                            exec);
}

}  // namespace dualmap::testutil
