#pragma once
// Internal: a list of SVG elements in px coordinates that knows its bounding box, so that a picture can be
// composed first and placed (offset) when the final viewBox is known.
#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace m2r::report::detail {

struct SvgElement {
  enum class Kind { Polygon, Polyline, Text, Raw };
  Kind kind = Kind::Raw;
  std::vector<Eigen::Vector2d> pts;  ///< px; for text: one point, the centre of the line (x) and its middle (y)
  std::string attrs;                 ///< extra attributes, already escaped, e.g. fill="#fff"
  std::string markup;                ///< text content (escaped markup, may hold tspans) or raw SVG
  double font_px = 0;
  double text_width = 0;             ///< estimated, px
  std::string anchor = "middle";     ///< start | middle | end
  bool counts_for_bounds = true;
};

class SvgCanvas {
 public:
  void polygon(std::vector<Eigen::Vector2d> pts, std::string attrs);
  void polyline(std::vector<Eigen::Vector2d> pts, std::string attrs);
  /// Text centred vertically on at.y(); `plain` is used to estimate the width, `markup` is written.
  void text(const Eigen::Vector2d& at, const std::string& plain, double font_px, std::string anchor,
            std::string attrs, const std::string& markup = {});
  /// Raw SVG (group open/close tags); no geometry.
  void raw(std::string svg);
  /// Box of every element's points and estimated text extents, px.
  Eigen::AlignedBox2d bounds() const;
  /// Appends the elements to `out`, each point shifted by `offset`.
  void write(std::string& out, const Eigen::Vector2d& offset) const;
  /// Appends every element of `other`, shifted by `offset`.
  void append(const SvgCanvas& other, const Eigen::Vector2d& offset);

  std::vector<SvgElement> elements;
};

/// "x,y x,y ..." with 2 decimals.
std::string pointList(const std::vector<Eigen::Vector2d>& pts, const Eigen::Vector2d& offset);

}  // namespace m2r::report::detail
