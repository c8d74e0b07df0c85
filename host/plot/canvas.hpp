#pragma once
// An RGB raster to draw charts on: filled rectangles, lines, and text in the 5 x 7 bitmap font
// (host/plot/bitmap_font.hpp) scaled by whole pixels, horizontal or turned to read upward.
#include <cstdint>
#include <string>
#include <vector>

#include "host/io/png.hpp"

namespace dualmap::plot {

struct Rgb {
  uint8_t r = 0, g = 0, b = 0;
};

class Canvas {
 public:
  /// A width x height picture filled with `background`. Throws Error("plot", ...) when a side
  /// is not in 1..16384.
  Canvas(int width, int height, Rgb background);

  int width() const { return image_.width; }
  int height() const { return image_.height; }

  /// Pixel (x, y), y down; outside the picture: ignored.
  void set(int x, int y, Rgb c);
  /// Rectangle [x0, x1) x [y0, y1), clipped.
  void fill_rect(int x0, int y0, int x1, int y1, Rgb c);
  /// Outline of [x0, x1) x [y0, y1).
  void rect(int x0, int y0, int x1, int y1, Rgb c);
  /// Horizontal line from x0 to x1 (inclusive) at y; dash > 0 draws dash pixels on, dash off.
  void hline(int x0, int x1, int y, Rgb c, int dash = 0);
  /// Vertical line from y0 to y1 (inclusive) at x.
  void vline(int x, int y0, int y1, Rgb c);

  /// Width of `text` in pixels at `scale` (kGlyphAdvance * scale per character, no trailing gap).
  static int text_width(const std::string& text, int scale);
  /// Height of a text line at `scale`.
  static int text_height(int scale);
  /// Draws `text` with its top-left corner at (x, y).
  void text(int x, int y, const std::string& text, Rgb c, int scale);
  /// Draws `text` turned 90 degrees counter-clockwise (reads bottom to top), its baseline
  /// start at the bottom-left corner (x, y).
  void text_up(int x, int y, const std::string& text, Rgb c, int scale);

  const PngImage& image() const { return image_; }
  /// Writes the picture as PNG atomically (write_png). Throws Error(path, ...).
  void save_png(const std::string& path) const;

 private:
  PngImage image_;
};

}  // namespace dualmap::plot
