#pragma once
// What `dualmap bench` measures: the kernels (through their public APIs in kernels/*.hpp) and
// the end-to-end pipeline stages, each as a function of (back-end, prepared scan) that returns
// its output for the comparison with the serial back-end.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "host/core/scan.hpp"
#include "host/seg/segmentation.hpp"
#include "kernels/backend.hpp"
#include "kernels/mesh.hpp"
#include "kernels/normals.hpp"

namespace dualmap::bench {

/// A scan grid size, rows x cols.
struct ScanSize {
  int rows = 0, cols = 0;
  std::string name() const;  ///< "181x361"
  size_t points() const { return static_cast<size_t>(rows) * cols; }
};

/// "RxC" with 2 <= R, C <= 8192; throws Error("--sizes", ...) otherwise.
ScanSize parse_size(const std::string& text);
/// Comma-separated sizes ("181x361,480x640"); throws Error("--sizes", ...) for an empty list or
/// a bad entry.
std::vector<ScanSize> parse_sizes(const std::string& text);
/// The default sizes: 181x361 (SICK LMS 200 on a nodding unit), 226x360, 480x640 (Kinect-class),
/// 1024x2048 (a modern lidar's panorama).
std::vector<ScanSize> default_sizes();

/// Everything the stages read, prepared once per size on the serial back-end (not timed).
struct BenchInput {
  ScanSize size;
  Scan scan;           ///< simulated office scan, with ranges, beam geometry and labels
  Mesh mesh;           ///< build_mesh (serial)
  Normals normals;     ///< estimate_normals, PCA (serial)
  Segmentation truth;  ///< segmentation_from_labels: planes for planarity and map insertion
};

/// Simulates the built-in "office" scene with a nodding scanner of `size` (fan 180 deg, tilt
/// -45..45 deg, steps chosen to give exactly rows x cols) and prepares the rest.
BenchInput make_bench_input(const ScanSize& size);

/// A stage's output, reduced to what the back-ends must agree on.
struct StageOutput {
  std::vector<std::vector<float>> floats;   ///< compared within the back-end's tolerance
  std::vector<std::vector<int64_t>> ints;   ///< compared exactly
};

/// "" when `got` equals `ref` (floats: same NaN pattern and |diff| <= tol; ints: equal), else
/// the first difference ("ints[0][17]: 3 != 4", "floats[1] size 10 != 12").
std::string compare_outputs(const StageOutput& ref, const StageOutput& got, float tol);

/// The tolerance compare_outputs uses for floats from back-end b: 0 for the CPU back-ends (the
/// same element functions with -ffp-contract=off agree bit for bit), kGpuNormalTol for
/// Vulkan (GPU sqrt / division / acos / cos rounding; the tolerance of the kernels' own tests,
/// docs/kernels.md). The normals stages compare grazing normals up to sign
/// (kernels/normals_compare.hpp).
float float_tolerance(Backend b);

struct StageDef {
  std::string name;     ///< "mesh", "segment cupec", ...
  bool kernel = true;   ///< a kernel (--kernels runs only these), else a pipeline stage
  bool on_vulkan = true;  ///< has a Vulkan implementation (else not run on Backend::Vulkan)
  std::function<StageOutput(const Exec&, const BenchInput&)> run;
  /// How this stage's output is checked against serial's: empty = compare_outputs. Returns ""
  /// or the first difference, and a note for the table (measured max |diff| and the like).
  std::function<std::string(const BenchInput&, const StageOutput& ref, const StageOutput& got,
                            float tol, std::string& note)>
      compare;
};

/// The stages in table order: kernels points, mesh, normals triangle, normals pca, planarity,
/// octree keys; pipelines segment cupec, segment przybylski, map insertion.
const std::vector<StageDef>& bench_stages();

}  // namespace dualmap::bench
