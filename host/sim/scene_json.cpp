#include "host/sim/scene_json.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "host/core/error.hpp"
#include "host/sim/builtin_scenes.hpp"

namespace dualmap::sim {
namespace {

using nlohmann::json;
using Vec3 = Eigen::Vector3d;

const char* const kWallNames[4] = {"east", "west", "north", "south"};
const char* const kMeshLabelNames[4] = {"nonplanar", "plane", "groups", "coplanar"};

/// Reads typed values out of one JSON object, reporting problems as "PATH.KEY: ...".
class Reader {
 public:
  Reader(const json& obj, std::string path, const std::string& source)
      : obj_(obj), path_(std::move(path)), source_(source) {
    if (!obj.is_object()) fail(path_, "expected an object");
  }
  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    throw Error(source_, where + ": " + what);
  }
  std::string at(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  bool has(const std::string& key) {
    seen_.insert(key);
    return obj_.contains(key);
  }
  double number(const std::string& key, double fallback) {
    if (!has(key)) return fallback;
    const json& v = obj_[key];
    if (!v.is_number() || !std::isfinite(v.get<double>())) fail(at(key), "expected a finite number");
    return v.get<double>();
  }
  int integer(const std::string& key, int fallback) {
    if (!has(key)) return fallback;
    const json& v = obj_[key];
    if (!v.is_number_integer()) fail(at(key), "expected an integer");
    return v.get<int>();
  }
  bool boolean(const std::string& key, bool fallback) {
    if (!has(key)) return fallback;
    if (!obj_[key].is_boolean()) fail(at(key), "expected true or false");
    return obj_[key].get<bool>();
  }
  std::string string(const std::string& key, const std::string& fallback) {
    if (!has(key)) return fallback;
    if (!obj_[key].is_string()) fail(at(key), "expected a string");
    return obj_[key].get<std::string>();
  }
  /// An array of `min_n`..3 numbers; missing entries stay as in `fallback`.
  Vec3 vec(const std::string& key, const Vec3& fallback, size_t min_n = 3) {
    if (!has(key)) return fallback;
    const json& v = obj_[key];
    if (!v.is_array() || v.size() < min_n || v.size() > 3)
      fail(at(key), "expected an array of " + std::to_string(min_n) +
                        (min_n < 3 ? " to 3" : "") + " numbers");
    Vec3 out = fallback;
    for (size_t k = 0; k < v.size(); ++k) {
      if (!v[k].is_number() || !std::isfinite(v[k].get<double>()))
        fail(at(key), "expected finite numbers");
      out[static_cast<int>(k)] = v[k].get<double>();
    }
    return out;
  }
  template <size_t N>
  int choice(const std::string& key, const char* const (&names)[N], int fallback) {
    const std::string s = string(key, "");
    if (s.empty() && !obj_.contains(key)) return fallback;
    for (size_t k = 0; k < N; ++k)
      if (s == names[k]) return static_cast<int>(k);
    std::string list;
    for (size_t k = 0; k < N; ++k) list += (k ? ", " : "") + std::string(names[k]);
    fail(at(key), "unknown value '" + s + "' (expected one of " + list + ")");
  }
  const json& raw(const std::string& key) {
    seen_.insert(key);
    return obj_[key];
  }
  /// Fails on any key that was never asked for (catches typos).
  void no_unknown_keys() const {
    for (auto it = obj_.begin(); it != obj_.end(); ++it)
      if (!seen_.count(it.key())) fail(at(it.key()), "unknown key");
  }

 private:
  const json& obj_;
  std::string path_;
  const std::string& source_;
  std::set<std::string> seen_;
};

PrimitiveKind parse_kind(Reader& r) {
  if (!r.has("type")) r.fail(r.at("type"), "missing (quad, hinge, box, cylinder, sphere, torus, stairs, room or mesh)");
  const std::string t = r.string("type", "");
  for (int k = 0; k <= static_cast<int>(PrimitiveKind::Mesh); ++k)
    if (t == primitive_kind_name(static_cast<PrimitiveKind>(k))) return static_cast<PrimitiveKind>(k);
  r.fail(r.at("type"), "unknown primitive type '" + t + "'");
}

Primitive parse_primitive(const json& j, const std::string& path, const std::string& source) {
  Reader r(j, path, source);
  Primitive p;
  p.kind = parse_kind(r);
  p.name = r.string("name", "");
  p.position = r.vec("position", Vec3::Zero());
  if (r.has("quaternion")) {
    const json& q = r.raw("quaternion");
    if (!q.is_array() || q.size() != 4) r.fail(r.at("quaternion"), "expected [w, x, y, z]");
    for (const json& e : q)
      if (!e.is_number()) r.fail(r.at("quaternion"), "expected [w, x, y, z]");
    Eigen::Quaterniond qq(q[0].get<double>(), q[1].get<double>(), q[2].get<double>(), q[3].get<double>());
    if (!(qq.norm() > 1e-9) || !qq.coeffs().allFinite()) r.fail(r.at("quaternion"), "zero or non-finite");
    p.rotation = qq.normalized();
  }
  if (r.has("rotation_deg")) {
    const Vec3 ypr = r.vec("rotation_deg", Vec3::Zero());
    p.rotation = rotation_from_ypr_deg(ypr[0], ypr[1], ypr[2]) * p.rotation;
  }
  if (r.has("yaw_deg")) p.rotation = rotation_from_ypr_deg(r.number("yaw_deg", 0), 0, 0) * p.rotation;
  const bool two_d = p.kind == PrimitiveKind::Quad || p.kind == PrimitiveKind::Hinge;
  p.size = r.vec("size", two_d ? Vec3(1, 1, 0) : Vec3::Ones(), two_d ? 2 : 3);
  p.radius = r.number("radius", p.radius);
  p.minor_radius = r.number("minor_radius", p.minor_radius);
  p.height = r.number("height", p.height);
  p.angle_deg = r.number("angle_deg", p.angle_deg);
  p.steps = r.integer("steps", p.steps);
  p.caps = r.boolean("caps", p.caps);
  p.planar = r.boolean("planar", p.planar);
  p.file = r.string("file", "");
  p.mesh_labels = static_cast<MeshLabels>(r.choice("labels", kMeshLabelNames, 0));
  p.scale = r.number("scale", p.scale);
  p.min_plane_area = r.number("min_plane_area", p.min_plane_area);
  if (r.has("openings")) {
    const json& list = r.raw("openings");
    if (!list.is_array()) r.fail(r.at("openings"), "expected an array");
    for (size_t k = 0; k < list.size(); ++k) {
      Reader o(list[k], r.at("openings") + "[" + std::to_string(k) + "]", source);
      Opening op;
      if (!o.has("wall")) o.fail(o.at("wall"), "missing (east, west, north or south)");
      op.wall = o.choice("wall", kWallNames, 0);
      op.center = o.number("center", op.center);
      op.width = o.number("width", op.width);
      op.bottom = o.number("bottom", op.bottom);
      op.height = o.number("height", op.height);
      o.no_unknown_keys();
      p.openings.push_back(op);
    }
  }
  r.no_unknown_keys();
  return p;
}

}  // namespace

SceneDesc parse_scene_json(const std::string& text, const std::string& source,
                           const std::string& base_dir) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::exception& e) {  // parse_error, and out_of_range for numbers like 1e999
    throw Error(source, std::string("invalid JSON: ") + e.what());
  }
  SceneDesc s;
  s.source = source;
  s.base_dir = base_dir;
  Reader r(doc, "", source);
  s.name = r.string("name", std::filesystem::path(source).stem().string());
  if (r.has("sensor")) {
    Reader sr(r.raw("sensor"), "sensor", source);
    s.sensor.position = sr.vec("position", s.sensor.position);
    s.sensor.yaw_deg = sr.number("yaw_deg", s.sensor.yaw_deg);
    sr.no_unknown_keys();
  }
  if (!r.has("primitives")) r.fail("primitives", "missing (an array of primitives)");
  const json& list = r.raw("primitives");
  if (!list.is_array() || list.empty()) r.fail("primitives", "expected a non-empty array");
  for (size_t k = 0; k < list.size(); ++k)
    s.primitives.push_back(parse_primitive(list[k], "primitives[" + std::to_string(k) + "]", source));
  r.no_unknown_keys();
  return s;
}

SceneDesc read_scene_json(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path, "cannot open scene file");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw Error(path, "read error");
  return parse_scene_json(ss.str(), path, std::filesystem::path(path).parent_path().string());
}

json scene_to_json(const SceneDesc& s) {
  auto v3 = [](const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); };
  json prims = json::array();
  for (const Primitive& p : s.primitives) {
    json j;
    j["type"] = primitive_kind_name(p.kind);
    if (!p.name.empty()) j["name"] = p.name;
    j["position"] = v3(p.position);
    j["quaternion"] = json::array({p.rotation.w(), p.rotation.x(), p.rotation.y(), p.rotation.z()});
    switch (p.kind) {
      case PrimitiveKind::Quad: j["size"] = json::array({p.size.x(), p.size.y()}); break;
      case PrimitiveKind::Hinge:
        j["size"] = json::array({p.size.x(), p.size.y()});
        j["angle_deg"] = p.angle_deg;
        break;
      case PrimitiveKind::Box: j["size"] = v3(p.size); break;
      case PrimitiveKind::Cylinder:
        j["radius"] = p.radius;
        j["height"] = p.height;
        j["caps"] = p.caps;
        break;
      case PrimitiveKind::Sphere: j["radius"] = p.radius; break;
      case PrimitiveKind::Torus:
        j["radius"] = p.radius;
        j["minor_radius"] = p.minor_radius;
        break;
      case PrimitiveKind::Stairs:
        j["size"] = v3(p.size);
        j["steps"] = p.steps;
        break;
      case PrimitiveKind::Room: {
        j["size"] = v3(p.size);
        json ops = json::array();
        for (const Opening& o : p.openings)
          ops.push_back({{"wall", kWallNames[o.wall & 3]}, {"center", o.center}, {"width", o.width},
                         {"bottom", o.bottom}, {"height", o.height}});
        j["openings"] = ops;
        break;
      }
      case PrimitiveKind::Mesh:
        j["file"] = p.file;
        j["labels"] = kMeshLabelNames[static_cast<int>(p.mesh_labels)];
        j["scale"] = p.scale;
        j["min_plane_area"] = p.min_plane_area;
        break;
    }
    if (!p.planar) j["planar"] = false;
    prims.push_back(j);
  }
  return {{"name", s.name},
          {"sensor", {{"position", v3(s.sensor.position)}, {"yaw_deg", s.sensor.yaw_deg}}},
          {"primitives", prims}};
}

json scanner_to_json(const ScannerConfig& c) {
  return {{"model", "SICK LMS 200 on a tilt unit"},
          {"fan_deg", c.fan_deg},
          {"step_deg", c.step_deg},
          {"max_range_m", c.max_range},
          {"noise_sigma_m", c.noise_sigma},
          {"bias_m", c.bias},
          {"quantization_m", c.quantization},
          {"max_incidence_deg", c.max_incidence_deg},
          {"mixed_prob", c.mixed_prob},
          {"mixed_min_jump_m", c.mixed_min_jump},
          {"tilt_unit", c.rotating ? "rotating" : "nodding"},
          {"tilt_min_deg", c.rotating ? 0.0 : c.tilt_min_deg},
          {"tilt_max_deg", c.rotating ? 360.0 - c.tilt_step_deg : c.tilt_max_deg},
          {"tilt_step_deg", c.tilt_step_deg},
          {"axis_offset_m", c.axis_offset},
          {"rows", c.rows()},
          {"cols", c.cols()},
          {"seed", c.seed}};
}

SceneDesc load_scene(const std::string& name_or_file, uint64_t seed, int objects) {
  const std::string& s = name_or_file;
  if (s.size() > 5 && s.compare(s.size() - 5, 5, ".json") == 0) return read_scene_json(s);
  return builtin_scene(s, seed, objects);
}

}  // namespace dualmap::sim
