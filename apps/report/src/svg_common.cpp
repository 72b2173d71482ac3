#include "m2r/report/svg_common.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace m2r::report {

namespace {
double clamp01(double v) { return std::clamp(v, 0.0, 1.0); }

Rgb hsl(double h, double s, double l) {
  // h in [0, 1), s and l in [0, 1]
  const double c = (1 - std::abs(2 * l - 1)) * s;
  const double hp = h * 6;
  const double x = c * (1 - std::abs(std::fmod(hp, 2.0) - 1));
  double r = 0, g = 0, b = 0;
  if (hp < 1) r = c, g = x;
  else if (hp < 2) r = x, g = c;
  else if (hp < 3) g = c, b = x;
  else if (hp < 4) g = x, b = c;
  else if (hp < 5) r = x, b = c;
  else r = c, b = x;
  const double m = l - c / 2;
  return {r + m, g + m, b + m};
}
}  // namespace

std::string Rgb::hex() const {
  char buf[8];
  auto ch = [](double v) { return static_cast<int>(std::lround(clamp01(v) * 255.0)); };
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", ch(r), ch(g), ch(b));
  return buf;
}

Rgb Rgb::scaled(double factor) const { return {clamp01(r * factor), clamp01(g * factor), clamp01(b * factor)}; }

Rgb Rgb::mixed(const Rgb& o, double t) const {
  return {clamp01((1 - t) * r + t * o.r), clamp01((1 - t) * g + t * o.g), clamp01((1 - t) * b + t * o.b)};
}

Rgb Rgb::fromHex(std::string_view hex) {
  auto digit = [&](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    throw std::invalid_argument("Rgb::fromHex: expected #rrggbb, got '" + std::string(hex) + "'");
  };
  if (hex.size() != 7 || hex[0] != '#')
    throw std::invalid_argument("Rgb::fromHex: expected #rrggbb, got '" + std::string(hex) + "'");
  auto channel = [&](int i) { return (digit(hex[1 + 2 * i]) * 16 + digit(hex[2 + 2 * i])) / 255.0; };
  return {channel(0), channel(1), channel(2)};
}

Rgb paletteColor(int i) {
  static const std::array<const char*, 9> tableau = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                                                     "#8c564b", "#e377c2", "#bcbd22", "#17becf"};
  if (i < 0) i = -i;
  if (i < static_cast<int>(tableau.size())) return Rgb::fromHex(tableau[static_cast<size_t>(i)]);
  const double golden = 0.3819660112501051;
  const double h = std::fmod(0.61 + golden * i, 1.0);
  const double l = (i % 3 == 0) ? 0.42 : (i % 3 == 1 ? 0.52 : 0.36);
  return hsl(h, 0.62, l);
}

double estimateTextWidth(std::string_view text, double font_px) {
  size_t chars = 0;
  for (unsigned char c : text)
    if ((c & 0xC0) != 0x80) ++chars;  // count UTF-8 code points, not bytes
  return 0.58 * font_px * static_cast<double>(chars);
}

}  // namespace m2r::report
