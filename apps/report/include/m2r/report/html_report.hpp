#pragma once
// A self-contained HTML page: inline CSS, inline SVG, tables; no scripts and no external resources, so a
// report opens anywhere and can be mailed as one file. Data files written beside it may be linked by
// relative paths (link()).
#include <string>
#include <string_view>
#include <vector>

namespace m2r::report {

struct HtmlTable {
  std::string caption;                         ///< "" = none
  std::vector<std::string> header;             ///< column titles
  std::vector<std::vector<std::string>> rows;  ///< cells (plain text, escaped when written)
  /// Columns whose cells are numbers: right-aligned with tabular digits. Empty: detected from the cells.
  std::vector<bool> numeric;
  std::string id;                              ///< HTML id of the table ("" = none)
};

/// One picture of a gallery or a figure: SVG markup (an <svg> document as the drawers return it).
struct HtmlFigure {
  std::string svg;
  std::string caption;
  std::string href = "";  ///< "" or a relative link shown after the caption (class="viewer": the 3-D viewer, docs/viewer.md)
};

/// Builds the page in order of the calls; str() returns the document. Text arguments are plain text
/// (escaped); html() takes trusted markup.
class HtmlReport {
 public:
  explicit HtmlReport(std::string title);

  HtmlReport& heading(std::string_view text, int level = 2, std::string_view id = {});
  HtmlReport& paragraph(std::string_view text);
  /// A definition list of key/value pairs (run parameters, versions, seeds).
  HtmlReport& keyValues(const std::vector<std::pair<std::string, std::string>>& items);
  HtmlReport& table(const HtmlTable& table);
  HtmlReport& figure(std::string_view svg, std::string_view caption = {}, std::string_view href = {});
  /// Small figures in a wrapping grid (e.g. one picture per configuration).
  HtmlReport& gallery(const std::vector<HtmlFigure>& figures, std::string_view id = {});
  /// A link to a file beside the report (relative path) or an anchor; absolute URLs are refused
  /// (std::invalid_argument) to keep the page self-contained.
  HtmlReport& link(std::string_view href, std::string_view text);
  HtmlReport& preformatted(std::string_view text);
  /// Trusted markup, written as is.
  HtmlReport& html(std::string_view markup);

  /// The whole document (<!DOCTYPE html> ... </html>).
  std::string str() const;

 private:
  std::string title_;
  std::string body_;
};

/// `svg` made ready to inline into HTML: any XML declaration or DOCTYPE before <svg> removed.
std::string inlineSvg(std::string_view svg);

/// `<a class="viewer" href="HREF">3-D view</a>`: the link of a picture to its 3-D viewer page (docs/viewer.md,
/// "Links": view.html#K, view.html#t=SECONDS). HREF must be relative (std::invalid_argument otherwise).
std::string viewerLink(std::string_view href);

}  // namespace m2r::report
