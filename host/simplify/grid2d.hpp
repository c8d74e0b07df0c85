#pragma once
// A uniform 2D grid over axis-aligned boxes (CSR cells), so that the polygon mode's geometric
// queries (edge crossings, points inside an ear, bridge visibility) look at nearby items only:
// near-linear instead of quadratic in the loop length.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace dualmap::simplify_detail {

struct Box2 {
  double x0, y0, x1, y1;
};

class BoxGrid {
 public:
  /// A grid over `bounds` with about one cell per item; then insert every box of `boxes`
  /// (item i = boxes[i]).
  BoxGrid(const Box2& bounds, const std::vector<Box2>& boxes) : b_(bounds) {
    const double w = std::max(b_.x1 - b_.x0, 1e-12), h = std::max(b_.y1 - b_.y0, 1e-12);
    const double items = static_cast<double>(std::max<size_t>(boxes.size(), 1));
    double cell = std::sqrt(w * h / items);
    cell = std::max({cell, w / 4096.0, h / 4096.0});
    nx_ = std::max(1, static_cast<int>(std::ceil(w / cell)));
    ny_ = std::max(1, static_cast<int>(std::ceil(h / cell)));
    inv_ = 1.0 / cell;
    start_.assign(static_cast<size_t>(nx_) * ny_ + 1, 0);
    for (const Box2& bx : boxes) visit_cells(bx, [&](size_t c) { ++start_[c + 1]; });
    for (size_t c = 0; c + 1 < start_.size(); ++c) start_[c + 1] += start_[c];
    item_.resize(start_.back());
    std::vector<uint32_t> fill(start_.begin(), start_.end() - 1);
    for (size_t i = 0; i < boxes.size(); ++i)
      visit_cells(boxes[i], [&](size_t c) { item_[fill[c]++] = static_cast<uint32_t>(i); });
  }

  /// Calls f(item) for every item whose box shares a cell with `q` (an item may come more than
  /// once when it spans several of those cells).
  template <class F>
  void query(const Box2& q, F&& f) const {
    visit_cells(q, [&](size_t c) {
      for (uint32_t k = start_[c]; k < start_[c + 1]; ++k) f(item_[k]);
    });
  }

 private:
  int clamp_x(double x) const {
    return static_cast<int>(std::clamp(std::floor((x - b_.x0) * inv_), 0.0, nx_ - 1.0));
  }
  int clamp_y(double y) const {
    return static_cast<int>(std::clamp(std::floor((y - b_.y0) * inv_), 0.0, ny_ - 1.0));
  }
  template <class F>
  void visit_cells(const Box2& q, F&& f) const {
    const int ix0 = clamp_x(q.x0), ix1 = clamp_x(q.x1), iy0 = clamp_y(q.y0), iy1 = clamp_y(q.y1);
    for (int iy = iy0; iy <= iy1; ++iy)
      for (int ix = ix0; ix <= ix1; ++ix) f(static_cast<size_t>(iy) * nx_ + ix);
  }
  Box2 b_;
  int nx_ = 1, ny_ = 1;
  double inv_ = 1.0;
  std::vector<uint32_t> start_, item_;
};

}  // namespace dualmap::simplify_detail
