#include "tools/dualmap/pipeline_options.hpp"

#include <cmath>

#include "host/core/error.hpp"

namespace dualmap::cli {

std::string method_list() {
  std::string s;
  for (const SegmentMethod& m : segment_methods()) s += "\n    " + m.name + ": " + m.description;
  return s.empty() ? "\n    (none registered in this build)" : s;
}

void add_segment_method_options(CLI::App* sub, SegmentOptions& options) {
  SegmentOptions* o = &options;
  sub->add_option_function<double>(
         "--sigma-p",
         [o](double v) {
           if (!(v > 0.0 && std::isfinite(v))) throw Error("--sigma-p", "must be a number > 0 (metres)");
           o->sigma_p = v;
         },
         "Point-plane distance threshold, metres (default: the method's)");
  sub->add_option_function<double>(
         "--sigma-n",
         [o](double v) {
           if (!(v > 0.0 && v < 2.0)) throw Error("--sigma-n", "must lie in (0, 2) (|n_i - n| of unit normals)");
           o->sigma_n = v;
         },
         "Normal-difference threshold |n_i - n| (default: the method's)");
  sub->add_option_function<int>(
         "--min-size",
         [o](int v) {
           if (v < 1) throw Error("--min-size", "must be >= 1 point");
           o->min_size = v;
         },
         "Smallest segment kept, points (default: the method's)");
  sub->add_option("--seed", o->seed, "Seed of the method's random choices")->capture_default_str();
  sub->add_option("--simplify", o->simplify,
                  "Planar mesh simplification for methods that have it: squares, polygon or none")
      ->capture_default_str()
      ->check(CLI::IsMember({"squares", "polygon", "none"}));
}

void add_map_grid_options(CLI::App* sub, DualMapOptions& options) {
  DualMapOptions* o = &options;
  sub->add_option("--resolution", o->grid.resolution, "Octree cell size, metres")
      ->default_val(0.05);
  sub->add_option("--depth", o->grid.depth, "Octree depth L (cube of 2^L cells per axis, 1..16)")
      ->default_val(16);
  sub->add_flag("--free-space", o->free_space,
                "Carve free space along every beam (OctoMap's rule)");
  sub->add_option("--max-range", o->max_range,
                  "Metres; longer and no-return beams carve up to it (default: no limit)");
}

}  // namespace dualmap::cli
