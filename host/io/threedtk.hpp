#pragma once
// 3DTK (slam6d) "uos" scans: scanNNN.3d holds one point per line, "x y z [extra columns]", in
// centimetres, in 3DTK's left-handed frame (x right, y up, z forward); scanNNN.pose holds the
// scan's pose: line 1 the translation x y z (cm), line 2 the Euler angles rx ry rz (degrees),
// applied as p_world = Rx(rx) * Ry(ry) * Rz(rz) * p + t (3DTK's EulerToMatrix4).
//
// dualmap works in metres in a right-handed frame with z up. The conversion (the inverse of
// 3DTK's own xyz import, ScanDataTransform_xyz) is
//     x = z_3dtk / 100   (forward)    y = -x_3dtk / 100   (left)    z = y_3dtk / 100   (up)
// i.e. p = C * p_3dtk / 100 with C = [[0,0,1],[-1,0,0],[0,1,0]] (det -1: the handedness flip).
// The pose converts to R = C * R_3dtk * C^T (a proper rotation) and t = C * t_3dtk / 100. The
// points stay in the scanner's frame; the pose becomes Scan::viewpoint.
#include <cstdint>
#include <string>
#include <vector>

#include "host/core/scan.hpp"

namespace dualmap {

struct ThreeDtkOptions {
  /// Ranges at or beyond this (metres) are "no return": a SICK LMS reports no echo as its
  /// saturation value 32.767 m, which 3DTK keeps as a point. They become NaN.
  double no_return_range_m = 32.75;
  /// Recover the rows x cols grid of a line scanner on a tilt unit (see read_3dtk).
  bool organize = true;
};

/// Reads a 3DTK .3d file (and the .pose beside it, same name with .pose, when present).
/// The first extra column, if any, becomes Scan::intensity; Scan::range gets each point's
/// range in metres (NaN for no return).
/// With options.organize, the grid of a 2D scanner swept about its own beam-0 axis (3DTK's
/// x: a SICK on a nodding unit) is recovered: each point's beam angle (its angle from that
/// axis) must be a multiple of the angular step (1, 0.5 or 0.25 degrees, detected); a row
/// ends where the beam index stops increasing; rows whose points were all dropped are
/// re-inserted where the tilt jumps by a multiple of the tilt step. Scan::beams then holds
/// beam_angle[c] (0 = forward, positive to the left) and tilt_angle[r] (pitch, positive =
/// beam pitched down): beam direction = Ry(tilt) * Rz(beam) * (1,0,0). When the points do
/// not fit such a grid, the scan is unorganized (1 x N) and beams stay empty.
/// Throws Error(path, ...) on an unreadable file, a line that is not 3+ finite numbers, lines
/// with differing column counts, no points at all, or a malformed .pose file.
Scan read_3dtk(const std::string& path, const ThreeDtkOptions& options = {});

/// read_3dtk on the bytes of a .3d file (no .pose is read); `name` is used in error messages.
Scan parse_3dtk(const std::string& name, const std::vector<uint8_t>& bytes,
                const ThreeDtkOptions& options = {});

/// Reads a 3DTK .pose file and converts it to dualmap's frame (metres, right-handed, z up).
/// Throws Error(path, ...) unless it holds exactly 6 finite numbers.
Pose read_3dtk_pose(const std::string& path);

/// read_3dtk_pose on the bytes of a .pose file; `name` is used in error messages.
Pose parse_3dtk_pose(const std::string& name, const std::vector<uint8_t>& bytes);

/// Converts a scan whose coordinates are in 3DTK's frame (e.g. a PCD exported by 3DTK, such
/// as andreashaus-scan000.pcd: centimetres, y up) to dualmap's: xyz and xyz_true (axes and
/// cm -> m), normal (axes), range (cm -> m), viewpoint (as a 3DTK pose). Beams are cleared.
void convert_from_3dtk_frame(Scan& scan);

/// 3DTK (cm, left-handed, y up) -> dualmap (m, right-handed, z up) for one point.
Eigen::Vector3d threedtk_to_dualmap(const Eigen::Vector3d& p_3dtk);

/// 3DTK pose (translation in cm, Euler angles in degrees) -> dualmap Pose.
Pose threedtk_pose_to_dualmap(const Eigen::Vector3d& t_cm, const Eigen::Vector3d& euler_deg);

}  // namespace dualmap
