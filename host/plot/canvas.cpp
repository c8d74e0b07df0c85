#include "host/plot/canvas.hpp"

#include <algorithm>

#include "host/core/error.hpp"
#include "host/plot/bitmap_font.hpp"

namespace dualmap::plot {

Canvas::Canvas(int width, int height, Rgb background) {
  if (width < 1 || height < 1 || width > 16384 || height > 16384)
    throw Error("plot", "picture size " + std::to_string(width) + " x " + std::to_string(height) +
                            " is outside 1..16384");
  image_.width = width;
  image_.height = height;
  image_.rgb.resize(static_cast<size_t>(width) * height * 3);
  for (size_t i = 0; i < image_.rgb.size(); i += 3) {
    image_.rgb[i] = background.r;
    image_.rgb[i + 1] = background.g;
    image_.rgb[i + 2] = background.b;
  }
}

void Canvas::set(int x, int y, Rgb c) {
  if (x < 0 || y < 0 || x >= image_.width || y >= image_.height) return;
  uint8_t* p = &image_.rgb[(static_cast<size_t>(y) * image_.width + x) * 3];
  p[0] = c.r;
  p[1] = c.g;
  p[2] = c.b;
}

void Canvas::fill_rect(int x0, int y0, int x1, int y1, Rgb c) {
  x0 = std::max(x0, 0);
  y0 = std::max(y0, 0);
  x1 = std::min(x1, image_.width);
  y1 = std::min(y1, image_.height);
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) set(x, y, c);
}

void Canvas::rect(int x0, int y0, int x1, int y1, Rgb c) {
  hline(x0, x1 - 1, y0, c);
  hline(x0, x1 - 1, y1 - 1, c);
  vline(x0, y0, y1 - 1, c);
  vline(x1 - 1, y0, y1 - 1, c);
}

void Canvas::hline(int x0, int x1, int y, Rgb c, int dash) {
  for (int x = std::min(x0, x1); x <= std::max(x0, x1); ++x)
    if (dash <= 0 || ((x - x0) / dash) % 2 == 0) set(x, y, c);
}

void Canvas::vline(int x, int y0, int y1, Rgb c) {
  for (int y = std::min(y0, y1); y <= std::max(y0, y1); ++y) set(x, y, c);
}

int Canvas::text_width(const std::string& text, int scale) {
  if (text.empty()) return 0;
  return static_cast<int>(text.size()) * kGlyphAdvance * scale - scale;
}

int Canvas::text_height(int scale) { return kGlyphHeight * scale; }

void Canvas::text(int x, int y, const std::string& s, Rgb c, int scale) {
  for (size_t k = 0; k < s.size(); ++k) {
    const uint8_t* rows = glyph_rows(s[k]);
    const int gx = x + static_cast<int>(k) * kGlyphAdvance * scale;
    for (int r = 0; r < kGlyphHeight; ++r)
      for (int col = 0; col < kGlyphWidth; ++col)
        if (rows[r] & (0x10 >> col))
          fill_rect(gx + col * scale, y + r * scale, gx + (col + 1) * scale, y + (r + 1) * scale, c);
  }
}

void Canvas::text_up(int x, int y, const std::string& s, Rgb c, int scale) {
  // Glyph pixel (col, row) of character k lands at (x + row, y - k * advance - col).
  for (size_t k = 0; k < s.size(); ++k) {
    const uint8_t* rows = glyph_rows(s[k]);
    const int gy = y - static_cast<int>(k) * kGlyphAdvance * scale;
    for (int r = 0; r < kGlyphHeight; ++r)
      for (int col = 0; col < kGlyphWidth; ++col)
        if (rows[r] & (0x10 >> col))
          fill_rect(x + r * scale, gy - (col + 1) * scale, x + (r + 1) * scale, gy - col * scale, c);
  }
}

void Canvas::save_png(const std::string& path) const {
  write_png(path, image_.width, image_.height, image_.rgb);
}

}  // namespace dualmap::plot
