#pragma once
// Pose lists (`dualmap map --poses FILE`): one scan pose per line, "x y z qx qy qz qw"
// (metres, unit quaternion, sensor -> world); '#' starts a comment, blank lines are skipped.
#include <cstdint>
#include <string>
#include <vector>

#include "host/core/scan.hpp"

namespace dualmap {

/// Parses pose-list bytes; `name` is used in error messages. Throws Error(name, "line N: ...")
/// on a line that is not exactly 7 finite numbers or whose quaternion is not of unit length
/// (|q| off by 1e-3 or more); the quaternion is normalized.
std::vector<Pose> parse_pose_list(const std::string& name, const std::vector<uint8_t>& bytes);

/// Reads a pose-list file. Throws Error(path, ...) when unreadable or malformed.
std::vector<Pose> read_pose_list(const std::string& path);

}  // namespace dualmap
