// 3DTK .3d/.pose reading, frame conversion and recovery of the tilt-unit grid.
#include "host/io/threedtk.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string_view>

#include "host/core/error.hpp"
#include "host/io/io_util.hpp"

namespace dualmap {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

/// C: 3DTK axes -> dualmap axes (x = z3, y = -x3, z = y3).
Eigen::Matrix3d axis_change() {
  Eigen::Matrix3d c;
  c << 0, 0, 1, -1, 0, 0, 0, 1, 0;
  return c;
}

struct RawPoints {
  std::vector<double> xyz;      ///< dualmap frame, metres
  std::vector<float> extra;     ///< first extra column, when the file has one
};

RawPoints parse_points(const std::string& path, const std::vector<uint8_t>& bytes) {
  RawPoints raw;
  const std::string_view text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  size_t pos = 0, line_no = 0, columns = 0;
  raw.xyz.reserve(bytes.size() / 8);
  while (pos < text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    const auto toks = io::split_tokens(text.substr(pos, end - pos));
    pos = end + 1;
    ++line_no;
    if (toks.empty()) continue;
    if (columns == 0) {
      if (toks.size() < 3)
        throw Error(path, "line " + std::to_string(line_no) + " has " +
                              std::to_string(toks.size()) + " values, a .3d line needs x y z");
      columns = toks.size();
    } else if (toks.size() != columns) {
      throw Error(path, "line " + std::to_string(line_no) + " has " + std::to_string(toks.size()) +
                            " values, earlier lines have " + std::to_string(columns));
    }
    double v[4];
    for (size_t k = 0; k < std::min<size_t>(columns, 4); ++k)
      if (!io::parse_number(toks[k], v[k]) || !std::isfinite(v[k]))
        throw Error(path, "line " + std::to_string(line_no) + ": '" + io::excerpt(toks[k]) +
                              "' is not a finite number");
    const Eigen::Vector3d p = threedtk_to_dualmap({v[0], v[1], v[2]});
    raw.xyz.insert(raw.xyz.end(), {p.x(), p.y(), p.z()});
    if (columns > 3) raw.extra.push_back(static_cast<float>(v[3]));
  }
  if (raw.xyz.empty()) throw Error(path, "holds no points");
  return raw;
}

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

/// The recovered grid: per point its (row, col), and the angles.
struct Grid {
  std::vector<int> row, col;
  int rows = 0, cols = 0;
  std::vector<float> beam_angle, tilt_angle;
};

/// Recovers the grid of a 2D scanner swept about its beam-0 axis (dualmap's -y). Returns
/// false when the points do not fit one.
bool recover_grid(const RawPoints& raw, Grid& g) {
  const size_t n = raw.xyz.size() / 3;
  std::vector<double> b(n, std::nan("")), tilt(n, std::nan(""));
  for (size_t i = 0; i < n; ++i) {
    const double x = raw.xyz[3 * i], y = raw.xyz[3 * i + 1], z = raw.xyz[3 * i + 2];
    const double h = std::hypot(x, z);
    if (h == 0 && y == 0) continue;                 // a point at the origin has no direction
    b[i] = std::atan2(h, -y);                       // angle from the sweep axis, [0, pi]
    if (h > 0.2 * std::abs(y) && h > 0) tilt[i] = std::atan2(-z, x);  // away from the axis
  }
  // Angular step: the coarsest of 1, 0.5, 0.25 degrees that 99% of the directions fit.
  double step = 0;
  for (double s : {1.0 * kDeg, 0.5 * kDeg, 0.25 * kDeg}) {
    size_t fit = 0, total = 0;
    for (double a : b)
      if (!std::isnan(a)) ++total, fit += std::abs(a / s - std::round(a / s)) * s < 0.02 * kDeg;
    if (total > 0 && fit >= total * 99 / 100) {
      step = s;
      break;
    }
  }
  if (step == 0) return false;
  // Columns from the beam angles; a row ends where the beam index stops increasing.
  g.row.assign(n, 0);
  g.col.assign(n, 0);
  int col_min = 1 << 30, col_max = -1, row = 0, prev = -1;
  for (size_t i = 0; i < n; ++i) {
    const int c = std::isnan(b[i]) ? prev + 1 : static_cast<int>(std::lround(b[i] / step));
    if (c <= prev) ++row;
    prev = c;
    g.row[i] = row;
    g.col[i] = c;
    col_min = std::min(col_min, c);
    col_max = std::max(col_max, c);
  }
  const int rows_found = row + 1;
  g.cols = col_max - col_min + 1;
  for (int& c : g.col) c -= col_min;
  // Tilt per row: the median of its points' tilt; every row must be one sweep.
  std::vector<std::vector<double>> per_row(rows_found);
  for (size_t i = 0; i < n; ++i)
    if (!std::isnan(tilt[i])) per_row[g.row[i]].push_back(tilt[i]);
  std::vector<double> row_tilt(rows_found);
  size_t off_row = 0, with_tilt = 0;
  for (int r = 0; r < rows_found; ++r) {
    row_tilt[r] = median(per_row[r]);
    for (double t : per_row[r]) ++with_tilt, off_row += std::abs(t - row_tilt[r]) > 0.1 * kDeg;
  }
  if (with_tilt == 0 || off_row > with_tilt / 20) return false;
  // Rows without a usable point take the tilt interpolated from their neighbours.
  std::vector<int> known;
  for (int r = 0; r < rows_found; ++r)
    if (!std::isnan(row_tilt[r])) known.push_back(r);
  for (int r = 0; r < rows_found; ++r) {
    if (!std::isnan(row_tilt[r])) continue;
    auto hi = std::upper_bound(known.begin(), known.end(), r);
    if (hi == known.begin()) row_tilt[r] = row_tilt[*hi];
    else if (hi == known.end()) row_tilt[r] = row_tilt[*(hi - 1)];
    else {
      const int a = *(hi - 1), c = *hi;
      row_tilt[r] = row_tilt[a] + (row_tilt[c] - row_tilt[a]) * (r - a) / (c - a);
    }
  }
  // Rows whose points were all dropped: where the tilt jumps by k >= 2 steps, insert k - 1.
  std::vector<double> diffs;
  for (int r = 0; r + 1 < rows_found; ++r) diffs.push_back(row_tilt[r + 1] - row_tilt[r]);
  const double tilt_step = diffs.empty() ? 0 : median(diffs);
  std::vector<int> new_index(rows_found);
  g.tilt_angle.clear();
  for (int r = 0; r < rows_found; ++r) {
    if (r > 0 && std::abs(tilt_step) > 0.01 * kDeg) {
      const double d = row_tilt[r] - row_tilt[r - 1];
      const long k = std::lround(d / tilt_step);
      if (k >= 2 && k < 10000 && std::abs(d - k * tilt_step) < 0.25 * std::abs(tilt_step))
        for (long j = 1; j < k; ++j)
          g.tilt_angle.push_back(static_cast<float>(row_tilt[r - 1] + j * tilt_step));
    }
    new_index[r] = static_cast<int>(g.tilt_angle.size());
    g.tilt_angle.push_back(static_cast<float>(row_tilt[r]));
  }
  for (int& r : g.row) r = new_index[r];
  g.rows = static_cast<int>(g.tilt_angle.size());
  g.beam_angle.resize(g.cols);
  for (int c = 0; c < g.cols; ++c)
    g.beam_angle[c] = static_cast<float>((c + col_min) * step - kPi / 2);  // 0 = forward
  return true;
}

}  // namespace

Eigen::Vector3d threedtk_to_dualmap(const Eigen::Vector3d& p) { return axis_change() * p / 100.0; }

Pose threedtk_pose_to_dualmap(const Eigen::Vector3d& t_cm, const Eigen::Vector3d& euler_deg) {
  // 3DTK's EulerToMatrix4: R = Rx(rx) * Ry(ry) * Rz(rz), angles in radians.
  const Eigen::Matrix3d r3 = (Eigen::AngleAxisd(euler_deg.x() * kDeg, Eigen::Vector3d::UnitX()) *
                              Eigen::AngleAxisd(euler_deg.y() * kDeg, Eigen::Vector3d::UnitY()) *
                              Eigen::AngleAxisd(euler_deg.z() * kDeg, Eigen::Vector3d::UnitZ()))
                                 .toRotationMatrix();
  const Eigen::Matrix3d c = axis_change();
  Pose pose;
  pose.q = Eigen::Quaterniond(c * r3 * c.transpose()).normalized();
  pose.t = c * t_cm / 100.0;
  return pose;
}

void convert_from_3dtk_frame(Scan& s) {
  auto convert = [](std::vector<float>& v, double scale) {
    for (size_t i = 0; i + 2 < v.size(); i += 3) {
      const float x = v[i], y = v[i + 1], z = v[i + 2];
      v[i] = static_cast<float>(z * scale);
      v[i + 1] = static_cast<float>(-x * scale);
      v[i + 2] = static_cast<float>(y * scale);
    }
  };
  convert(s.xyz, 0.01);
  convert(s.xyz_true, 0.01);
  convert(s.normal, 1.0);
  for (float& r : s.range) r *= 0.01f;
  const Eigen::Matrix3d c = axis_change();
  s.viewpoint.t = c * s.viewpoint.t / 100.0;
  s.viewpoint.q = Eigen::Quaterniond(c * s.viewpoint.q.normalized().toRotationMatrix() * c.transpose());
  s.beams = BeamGeometry{};
}

Pose read_3dtk_pose(const std::string& path) {
  return parse_3dtk_pose(path, io::read_file_bytes(path));
}

Pose parse_3dtk_pose(const std::string& path, const std::vector<uint8_t>& bytes) {
  const auto toks =
      io::split_tokens(std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
  const std::vector<std::string_view>& values = toks;
  if (values.size() != 6)
    throw Error(path, "a .pose file needs 6 numbers (x y z in cm, rx ry rz in degrees), found " +
                          std::to_string(values.size()));
  double v[6];
  for (int k = 0; k < 6; ++k)
    if (!io::parse_number(values[k], v[k]) || !std::isfinite(v[k]))
      throw Error(path, "pose value '" + io::excerpt(values[k]) + "' is not a finite number");
  return threedtk_pose_to_dualmap({v[0], v[1], v[2]}, {v[3], v[4], v[5]});
}

Scan read_3dtk(const std::string& path, const ThreeDtkOptions& options) {
  Scan s = parse_3dtk(path, io::read_file_bytes(path), options);
  std::filesystem::path pose_path(path);
  pose_path.replace_extension(".pose");
  std::error_code ec;
  if (std::filesystem::exists(pose_path, ec)) s.viewpoint = read_3dtk_pose(pose_path.string());
  return s;
}

Scan parse_3dtk(const std::string& path, const std::vector<uint8_t>& bytes,
                const ThreeDtkOptions& options) {
  const RawPoints raw = parse_points(path, bytes);
  const size_t n = raw.xyz.size() / 3;
  Scan s;
  s.source = path;
  Grid g;
  const bool organized = options.organize && recover_grid(raw, g);
  if (organized) {
    s.resize(g.rows, g.cols);
    s.beams.beam_angle = g.beam_angle;
    s.beams.tilt_angle = g.tilt_angle;
    s.beams.axis_offset = 0.0f;
    s.beams.rotating = false;
  } else {
    s.resize(1, static_cast<int>(n));
  }
  s.range.assign(s.size(), std::nanf(""));
  if (!raw.extra.empty()) s.intensity.assign(s.size(), std::nanf(""));
  for (size_t i = 0; i < n; ++i) {
    const size_t cell = organized ? static_cast<size_t>(g.row[i]) * g.cols + g.col[i] : i;
    const double* p = &raw.xyz[3 * i];
    const double r = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
    if (!raw.extra.empty()) s.intensity[cell] = raw.extra[i];
    if (r >= options.no_return_range_m) continue;  // SICK "no echo": stays NaN
    for (int k = 0; k < 3; ++k) s.xyz[3 * cell + k] = static_cast<float>(p[k]);
    s.range[cell] = static_cast<float>(r);
  }
  return s;
}

}  // namespace dualmap
