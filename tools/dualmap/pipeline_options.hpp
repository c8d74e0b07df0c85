#pragma once
// Options shared by several subcommands, registered once so that `dualmap segment`,
// `dualmap map` and `dualmap batch` spell and check them the same way.
#include <CLI/CLI.hpp>
#include <string>

#include "host/dualmap/dual_map.hpp"
#include "host/seg/methods.hpp"

namespace dualmap::cli {

/// The registered methods as "\n    name: description" lines for --help.
std::string method_list();

/// --sigma-p, --sigma-n, --min-size, --seed and --simplify (the method options of
/// `dualmap segment`); parsed values land in `options`.
void add_segment_method_options(CLI::App* sub, SegmentOptions& options);

/// --resolution, --depth, --free-space and --max-range (the octree options of `dualmap map`);
/// parsed values land in `options`.
void add_map_grid_options(CLI::App* sub, DualMapOptions& options);

}  // namespace dualmap::cli
