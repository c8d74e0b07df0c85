// The registry entry of Cupec's method: SegmentOptions -> CupecParams.
#include <cmath>

#include "host/core/error.hpp"
#include "host/seg/cupec/cupec.hpp"
#include "host/seg/methods.hpp"

namespace dualmap {

Segmentation segment_cupec_options(const Exec& exec, const Scan& scan, const Mesh& mesh,
                                   const Normals& normals, const SegmentOptions& options) {
  CupecParams p;
  // The option names in the errors: these values come from the CLI (segment, batch).
  if (options.sigma_p && !(*options.sigma_p > 0.0 && std::isfinite(*options.sigma_p)))
    throw Error("--sigma-p", "must be a number > 0 (metres)");
  if (options.sigma_n && !(*options.sigma_n > 0.0 && *options.sigma_n < 2.0))
    throw Error("--sigma-n", "must lie in (0, 2) (|n_i - n| of unit normals)");
  if (options.min_size && *options.min_size < 1) throw Error("--min-size", "must be >= 1 point");
  if (options.sigma_p) p.sigma_p = *options.sigma_p;
  if (options.sigma_n) p.sigma_n = *options.sigma_n;
  if (options.min_size) p.min_size = *options.min_size;
  p.seed = options.seed;
  return segment_cupec(exec, scan, mesh, normals, p);
}

}  // namespace dualmap
