// Pose lists: "x y z qx qy qz qw" per line.
#include "host/io/pose_list.hpp"

#include <cmath>
#include <string_view>

#include "host/core/error.hpp"
#include "host/io/io_util.hpp"

namespace dualmap {

std::vector<Pose> parse_pose_list(const std::string& name, const std::vector<uint8_t>& bytes) {
  const std::string_view text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  std::vector<Pose> poses;
  size_t pos = 0, line_no = 0;
  while (pos < text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (const size_t h = line.find('#'); h != std::string_view::npos) line = line.substr(0, h);
    const auto toks = io::split_tokens(line);
    if (toks.empty()) continue;
    const std::string where = "line " + std::to_string(line_no) + ": ";
    if (toks.size() != 7)
      throw Error(name, where + "expected 7 numbers x y z qx qy qz qw, found " +
                            std::to_string(toks.size()) + " values");
    double v[7];
    for (int k = 0; k < 7; ++k)
      if (!io::parse_number(toks[k], v[k]) || !std::isfinite(v[k]))
        throw Error(name, where + "'" + io::excerpt(toks[k]) + "' is not a finite number");
    Pose p;
    p.t = Eigen::Vector3d(v[0], v[1], v[2]);
    p.q = Eigen::Quaterniond(v[6], v[3], v[4], v[5]);
    if (!(std::abs(p.q.norm() - 1.0) < 1e-3))
      throw Error(name, where + "quaternion is not of unit length");
    p.q.normalize();
    poses.push_back(p);
  }
  return poses;
}

std::vector<Pose> read_pose_list(const std::string& path) {
  return parse_pose_list(path, io::read_file_bytes(path));
}

}  // namespace dualmap
