#pragma once
// A tiny 5 x 7 bitmap font (printable ASCII 32..126, drawn for this project) for the labels
// of the charts dualmap draws into PNG pictures (host/plot/bar_chart.hpp).
#include <cstdint>

namespace dualmap::plot {

inline constexpr int kGlyphWidth = 5;   ///< pixels per glyph column at scale 1
inline constexpr int kGlyphHeight = 7;  ///< pixels per glyph row at scale 1
inline constexpr int kGlyphAdvance = 6; ///< glyph width plus one column of spacing

/// The 7 rows of character `c`, top row first; bit 4 of a row is the leftmost pixel. A
/// character outside 32..126 gives the glyph of '?'.
const uint8_t* glyph_rows(char c);

}  // namespace dualmap::plot
