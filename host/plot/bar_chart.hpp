#pragma once
// Grouped bar charts as PNG pictures: one panel per block of data (e.g. one scan size), groups
// along x (e.g. stages), one coloured bar per series (e.g. back-end) with its value printed
// above it, a y axis with ticks and a label, a title, a legend and an optional dashed
// reference line (e.g. 1.0 = as fast as serial).
#include <limits>
#include <string>
#include <vector>

#include "host/plot/canvas.hpp"

namespace dualmap::plot {

struct BarPanel {
  std::string title;                        ///< printed above the panel
  std::vector<std::string> groups;          ///< x labels; words go on separate lines
  std::vector<std::vector<double>> values;  ///< [series][group]; NaN (or < 0) = no bar
};

struct BarChart {
  std::string title;
  std::string y_label;
  std::vector<std::string> series;  ///< legend entries, in colour order
  std::vector<BarPanel> panels;
  double reference = std::numeric_limits<double>::quiet_NaN();  ///< dashed line; NaN = none
  std::string value_suffix;         ///< appended to the y tick labels (e.g. "x")
  std::string footnote;             ///< one line under the last panel ("" = none)
};

/// The fixed colour of series i (distinct, readable on white).
Rgb series_colour(size_t i);

/// "Nice" y-axis step (1, 2 or 5 times a power of ten) for about `ticks` steps up to `top`.
double nice_step(double top, int ticks);

/// Draws the chart. Throws Error("plot", ...) when a panel's values do not have one row per
/// series and one entry per group, or there are no panels.
Canvas render_bar_chart(const BarChart& chart);

}  // namespace dualmap::plot
