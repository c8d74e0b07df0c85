#include "host/plot/bar_chart.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "host/core/error.hpp"

namespace dualmap::plot {

namespace {

constexpr Rgb kWhite{255, 255, 255}, kBlack{0, 0, 0}, kGrid{225, 225, 225}, kGreyText{90, 90, 90};
constexpr int kScale = 2;         // labels: 10 x 14 pixel glyphs
constexpr int kSmall = 1;         // bar values
constexpr int kLeft = 110, kRight = 30, kPanelHeight = 300, kPanelGap = 130, kTop = 110;

std::vector<std::string> words(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::string> w;
  for (std::string t; in >> t;) w.push_back(t);
  return w;
}

bool has_bar(double v) { return std::isfinite(v) && v >= 0; }

std::string format_value(double v, const std::string& suffix) {
  char buf[32];
  std::snprintf(buf, sizeof buf, v >= 100 ? "%.0f" : v >= 10 ? "%.1f" : "%.2f", v);
  return buf + suffix;
}

}  // namespace

Rgb series_colour(size_t i) {
  static const Rgb palette[] = {{110, 110, 110}, {31, 119, 180}, {255, 127, 14}, {44, 160, 44},
                                {214, 39, 40},   {148, 103, 189}, {140, 86, 75}, {227, 119, 194}};
  return palette[i % (sizeof palette / sizeof palette[0])];
}

double nice_step(double top, int ticks) {
  if (!(top > 0) || ticks < 1) return 1.0;
  const double raw = top / ticks;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * p >= raw) return m * p;
  return 10 * p;
}

Canvas render_bar_chart(const BarChart& chart) {
  if (chart.panels.empty()) throw Error("plot", "a bar chart needs at least one panel");
  size_t max_groups = 0;
  int label_w = 0;
  for (const BarPanel& p : chart.panels) {
    if (p.values.size() != chart.series.size())
      throw Error("plot", "panel '" + p.title + "' has " + std::to_string(p.values.size()) +
                              " value rows for " + std::to_string(chart.series.size()) + " series");
    for (const auto& row : p.values)
      if (row.size() != p.groups.size())
        throw Error("plot", "panel '" + p.title + "' has a value row of " +
                                std::to_string(row.size()) + " for " +
                                std::to_string(p.groups.size()) + " groups");
    max_groups = std::max(max_groups, p.groups.size());
    for (const std::string& g : p.groups)
      for (const std::string& w : words(g)) label_w = std::max(label_w, Canvas::text_width(w, kScale));
  }
  const int nseries = static_cast<int>(std::max<size_t>(chart.series.size(), 1));
  const int bar_w = 22;
  const int group_w = std::max(label_w + 20, nseries * bar_w + 24);
  const int plot_w = static_cast<int>(std::max<size_t>(max_groups, 1)) * group_w;
  const int width = kLeft + plot_w + kRight;
  const int height =
      kTop + static_cast<int>(chart.panels.size()) * (kPanelHeight + kPanelGap) - kPanelGap + 90;
  Canvas cv(width, height, kWhite);

  cv.text(kLeft, 20, chart.title, kBlack, kScale + 1);
  // Legend: one swatch and name per series, in a row under the title.
  int lx = kLeft;
  for (size_t s = 0; s < chart.series.size(); ++s) {
    cv.fill_rect(lx, 60, lx + 18, 78, series_colour(s));
    cv.text(lx + 24, 62, chart.series[s], kBlack, kScale);
    lx += 24 + Canvas::text_width(chart.series[s], kScale) + 30;
  }

  for (size_t pi = 0; pi < chart.panels.size(); ++pi) {
    const BarPanel& p = chart.panels[pi];
    const int y0 = kTop + static_cast<int>(pi) * (kPanelHeight + kPanelGap) + 30;  // plot top
    const int y1 = y0 + kPanelHeight - 30;                                          // x axis
    double top = std::isfinite(chart.reference) ? chart.reference : 0.0;
    for (const auto& row : p.values)
      for (double v : row)
        if (has_bar(v)) top = std::max(top, v);
    const double step = nice_step(top > 0 ? top * 1.1 : 1.0, 5);
    const double ymax = step * std::ceil((top > 0 ? top * 1.1 : 1.0) / step);
    auto ypix = [&](double v) { return y1 - static_cast<int>(std::lround(v / ymax * (y1 - y0))); };

    cv.text(kLeft, y0 - 26, p.title, kBlack, kScale);
    for (double t = 0; t <= ymax + 1e-9 * ymax; t += step) {  // ticks, grid, tick labels
      const int y = ypix(t);
      cv.hline(kLeft, kLeft + plot_w, y, kGrid);
      cv.hline(kLeft - 6, kLeft - 1, y, kBlack);
      const std::string lab = format_value(t, chart.value_suffix);
      cv.text(kLeft - 10 - Canvas::text_width(lab, kScale), y - Canvas::text_height(kScale) / 2,
              lab, kBlack, kScale);
    }
    cv.text_up(14, (y0 + y1) / 2 + Canvas::text_width(chart.y_label, kScale) / 2, chart.y_label,
               kBlack, kScale);
    for (size_t g = 0; g < p.groups.size(); ++g) {
      const int gx = kLeft + static_cast<int>(g) * group_w;
      const int bars_x = gx + (group_w - nseries * bar_w) / 2;
      for (size_t s = 0; s < p.values.size(); ++s) {
        const double v = p.values[s][g];
        const int bx = bars_x + static_cast<int>(s) * bar_w;
        if (!has_bar(v)) {
          cv.text(bx + 4, y1 - 10, "-", kGreyText, kSmall);  // not run on this back-end
          continue;
        }
        const int by = std::min(ypix(v), y1 - 1);
        cv.fill_rect(bx + 2, by, bx + bar_w - 2, y1, series_colour(s));
        const std::string lab = format_value(v, "");
        cv.text_up(bx + bar_w / 2 - 3, by - 4, lab, kBlack, kSmall);
      }
      const std::vector<std::string> w = words(p.groups[g]);
      for (size_t k = 0; k < w.size(); ++k)
        cv.text(gx + (group_w - Canvas::text_width(w[k], kScale)) / 2,
                y1 + 10 + static_cast<int>(k) * (Canvas::text_height(kScale) + 4), w[k], kBlack,
                kScale);
    }
    if (std::isfinite(chart.reference) && chart.reference <= ymax)
      cv.hline(kLeft, kLeft + plot_w, ypix(chart.reference), kBlack, 6);
    cv.vline(kLeft, y0, y1, kBlack);
    cv.hline(kLeft, kLeft + plot_w, y1, kBlack);
  }
  cv.text(kLeft, height - 24, chart.footnote, kGreyText, kScale);
  return cv;
}

}  // namespace dualmap::plot
