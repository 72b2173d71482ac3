#include "svg_canvas.hpp"

#include "m2r/report/svg_common.hpp"

namespace m2r::report::detail {

void SvgCanvas::polygon(std::vector<Eigen::Vector2d> pts, std::string attrs) {
  SvgElement e;
  e.kind = SvgElement::Kind::Polygon;
  e.pts = std::move(pts);
  e.attrs = std::move(attrs);
  elements.push_back(std::move(e));
}

void SvgCanvas::polyline(std::vector<Eigen::Vector2d> pts, std::string attrs) {
  SvgElement e;
  e.kind = SvgElement::Kind::Polyline;
  e.pts = std::move(pts);
  e.attrs = std::move(attrs);
  elements.push_back(std::move(e));
}

void SvgCanvas::text(const Eigen::Vector2d& at, const std::string& plain, double font_px, std::string anchor,
                     std::string attrs, const std::string& markup) {
  SvgElement e;
  e.kind = SvgElement::Kind::Text;
  e.pts = {at};
  e.markup = markup.empty() ? xmlEscape(plain) : markup;
  e.font_px = font_px;
  e.text_width = estimateTextWidth(plain, font_px);
  e.anchor = std::move(anchor);
  e.attrs = std::move(attrs);
  elements.push_back(std::move(e));
}

void SvgCanvas::raw(std::string svg) {
  SvgElement e;
  e.kind = SvgElement::Kind::Raw;
  e.markup = std::move(svg);
  e.counts_for_bounds = false;
  elements.push_back(std::move(e));
}

Eigen::AlignedBox2d SvgCanvas::bounds() const {
  Eigen::AlignedBox2d box;
  for (const SvgElement& e : elements) {
    if (!e.counts_for_bounds) continue;
    if (e.kind == SvgElement::Kind::Text) {
      const Eigen::Vector2d p = e.pts.front();
      double x0 = p.x() - e.text_width / 2, x1 = p.x() + e.text_width / 2;
      if (e.anchor == "start") x0 = p.x(), x1 = p.x() + e.text_width;
      if (e.anchor == "end") x0 = p.x() - e.text_width, x1 = p.x();
      box.extend(Eigen::Vector2d(x0, p.y() - 0.6 * e.font_px));
      box.extend(Eigen::Vector2d(x1, p.y() + 0.6 * e.font_px));
    } else {
      for (const auto& p : e.pts) box.extend(p);
    }
  }
  return box;
}

std::string pointList(const std::vector<Eigen::Vector2d>& pts, const Eigen::Vector2d& offset) {
  std::string s;
  for (size_t i = 0; i < pts.size(); ++i) {
    if (i) s += ' ';
    s += formatNumber(pts[i].x() + offset.x(), 2) + "," + formatNumber(pts[i].y() + offset.y(), 2);
  }
  return s;
}

void SvgCanvas::write(std::string& out, const Eigen::Vector2d& offset) const {
  for (const SvgElement& e : elements) {
    switch (e.kind) {
      case SvgElement::Kind::Polygon:
        out += "<polygon points=\"" + pointList(e.pts, offset) + "\" " + e.attrs + "/>\n";
        break;
      case SvgElement::Kind::Polyline:
        out += "<polyline points=\"" + pointList(e.pts, offset) + "\" fill=\"none\" " + e.attrs + "/>\n";
        break;
      case SvgElement::Kind::Text: {
        const Eigen::Vector2d p = e.pts.front() + offset;
        out += "<text x=\"" + formatNumber(p.x(), 2) + "\" y=\"" + formatNumber(p.y() + 0.35 * e.font_px, 2) +
               "\" font-size=\"" + formatNumber(e.font_px, 1) + "\" text-anchor=\"" + e.anchor + "\"" +
               (e.attrs.empty() ? "" : " " + e.attrs) + ">" + e.markup + "</text>\n";
        break;
      }
      case SvgElement::Kind::Raw:
        out += e.markup + "\n";
        break;
    }
  }
}

void SvgCanvas::append(const SvgCanvas& other, const Eigen::Vector2d& offset) {
  for (SvgElement e : other.elements) {
    for (auto& p : e.pts) p += offset;
    elements.push_back(std::move(e));
  }
}

}  // namespace m2r::report::detail
