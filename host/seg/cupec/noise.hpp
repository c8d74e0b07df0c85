#pragma once
// Internal to host/seg/cupec (and its tests): the per-vertex residuals behind estimate_noise.
#include "host/core/scan.hpp"
#include "kernels/backend.hpp"
#include "kernels/mesh.hpp"
#include "kernels/normals.hpp"

namespace dualmap {

/// out[v] (scan.size() entries) = the median of |n_v . (p_u - p_v)| over v's mesh neighbours u
/// with a finite residual, metres, or NaN when v has no finite normal or fewer than 3 of them;
/// estimate_noise takes the median of the finite ones. The same bits on every back-end and
/// instruction set. Inputs must match the scan grid (estimate_noise checks).
void noise_residuals(const Exec& exec, const Scan& scan, const Mesh& mesh,
                     const Normals& normals, float* out);

}  // namespace dualmap
