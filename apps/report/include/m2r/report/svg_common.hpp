#pragma once
// Small pieces shared by every SVG and HTML writer of m2r::report: colours, text widths.
#include <string>
#include <string_view>

#include "m2r/topology/text.hpp"

namespace m2r::report {

/// An sRGB colour, each channel in [0, 1].
struct Rgb {
  double r = 0, g = 0, b = 0;
  /// "#rrggbb" (channels clamped to [0, 1] and rounded).
  std::string hex() const;
  /// Every channel multiplied by `factor` (darker below 1), clamped.
  Rgb scaled(double factor) const;
  /// (1 - t) * this + t * other.
  Rgb mixed(const Rgb& other, double t) const;
  /// Parses "#rrggbb"; throws std::invalid_argument on anything else.
  static Rgb fromHex(std::string_view hex);
};

/// Colour number `i` (i >= 0) of a palette of well-separated hues: the first nine are Tableau's (without
/// its grey, which reads as the floor), later ones step round the hue circle by the golden angle.
Rgb paletteColor(int i);

// Escaping and number formatting are topology's, shared with the URDF/MJCF writers (m2r/topology/text.hpp):
// formatNumber(v, decimals) and xmlEscape(text).
using m2r::formatNumber;
using m2r::xmlEscape;

/// Rough width in px of `text` in a sans-serif font of size `font_px` (0.58 em per character; used to
/// leave room for labels when fitting a viewBox, not for typesetting).
double estimateTextWidth(std::string_view text, double font_px);

}  // namespace m2r::report
