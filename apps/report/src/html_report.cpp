#include "m2r/report/html_report.hpp"

#include <cctype>
#include <cstdlib>
#include <stdexcept>

#include "m2r/report/svg_common.hpp"

namespace m2r::report {

namespace {

const char* kCss = R"(body{font-family:"DejaVu Sans",Helvetica,Arial,sans-serif;color:#1d1d1d;background:#fafafa;
margin:0;padding:24px 32px;line-height:1.45;max-width:1200px}
h1{font-size:1.6em;margin:0 0 .6em}h2{font-size:1.25em;margin:1.6em 0 .5em;border-bottom:1px solid #ddd;padding-bottom:.2em}
h3{font-size:1.05em;margin:1.2em 0 .4em}
table{border-collapse:collapse;margin:.6em 0 1em;background:#fff;font-size:.92em}
caption{caption-side:top;text-align:left;font-weight:bold;padding:.3em 0}
th,td{border:1px solid #d6d6d6;padding:.28em .6em}th{background:#eef1f5;text-align:left}
td.num,th.num{text-align:right;font-variant-numeric:tabular-nums}
tbody tr:nth-child(even){background:#f7f8fa}
figure{margin:.8em 0 1.2em;background:#fff;border:1px solid #e2e2e2;padding:8px;display:inline-block;max-width:100%}
figure svg{max-width:100%;height:auto;display:block}
figcaption{font-size:.88em;color:#555;margin-top:.3em}
.gallery{display:flex;flex-wrap:wrap;gap:10px}.gallery figure{margin:0}
dl.kv{display:grid;grid-template-columns:max-content auto;gap:.15em 1em;font-size:.92em}dl.kv dt{color:#555}dl.kv dd{margin:0}
pre{background:#fff;border:1px solid #e2e2e2;padding:.6em;overflow:auto;font-size:.88em}
)";

bool looksNumeric(const std::string& s) {
  if (s.empty()) return false;
  const char* b = s.c_str();
  char* end = nullptr;
  std::strtod(b, &end);
  return end != b && *end == '\0';
}

}  // namespace

std::string viewerLink(std::string_view href) {
  const std::string h(href);
  const auto colon = h.find(':');
  const auto slash = h.find('/');
  if (h.empty() || h.rfind("//", 0) == 0 || (colon != std::string::npos && (slash == std::string::npos || colon < slash)))
    throw std::invalid_argument("viewerLink: expected a relative path, got '" + h + "'");
  return "<a class=\"viewer\" href=\"" + xmlEscape(h) + "\">3-D view</a>";
}

std::string inlineSvg(std::string_view svg) {
  const size_t at = svg.find("<svg");
  return std::string(at == std::string_view::npos ? svg : svg.substr(at));
}

HtmlReport::HtmlReport(std::string title) : title_(std::move(title)) {}

HtmlReport& HtmlReport::heading(std::string_view text, int level, std::string_view id) {
  if (level < 1 || level > 6) throw std::invalid_argument("HtmlReport::heading: expected level 1..6, got " + std::to_string(level));
  const char tag[3] = {'h', static_cast<char>('0' + level), '\0'};
  body_ += '<';
  body_ += tag;
  if (!id.empty()) body_ += " id=\"" + xmlEscape(id) + "\"";
  body_ += '>';
  body_ += xmlEscape(text);
  body_ += "</";
  body_ += tag;
  body_ += ">\n";
  return *this;
}

HtmlReport& HtmlReport::paragraph(std::string_view text) {
  body_ += "<p>" + xmlEscape(text) + "</p>\n";
  return *this;
}

HtmlReport& HtmlReport::keyValues(const std::vector<std::pair<std::string, std::string>>& items) {
  body_ += "<dl class=\"kv\">\n";
  for (const auto& [k, v] : items) body_ += "<dt>" + xmlEscape(k) + "</dt><dd>" + xmlEscape(v) + "</dd>\n";
  body_ += "</dl>\n";
  return *this;
}

HtmlReport& HtmlReport::table(const HtmlTable& t) {
  const size_t cols = t.header.size();
  std::vector<bool> numeric = t.numeric;
  if (numeric.empty()) {
    numeric.assign(cols, !t.rows.empty());
    for (const auto& row : t.rows)
      for (size_t c = 0; c < cols; ++c)
        if (c >= row.size() || !looksNumeric(row[c])) numeric[c] = false;
  }
  numeric.resize(cols, false);
  body_ += "<table" + (t.id.empty() ? std::string() : " id=\"" + xmlEscape(t.id) + "\"") + ">\n";
  if (!t.caption.empty()) body_ += "<caption>" + xmlEscape(t.caption) + "</caption>\n";
  body_ += "<thead><tr>";
  for (size_t c = 0; c < cols; ++c)
    body_ += std::string(numeric[c] ? "<th class=\"num\">" : "<th>") + xmlEscape(t.header[c]) + "</th>";
  body_ += "</tr></thead>\n<tbody>\n";
  for (const auto& row : t.rows) {
    if (row.size() != cols)
      throw std::invalid_argument("HtmlReport::table: a row has " + std::to_string(row.size()) + " cells, expected " +
                                  std::to_string(cols) + " (one per header column)");
    body_ += "<tr>";
    for (size_t c = 0; c < cols; ++c)
      body_ += std::string(numeric[c] ? "<td class=\"num\">" : "<td>") + xmlEscape(row[c]) + "</td>";
    body_ += "</tr>\n";
  }
  body_ += "</tbody>\n</table>\n";
  return *this;
}

HtmlReport& HtmlReport::figure(std::string_view svg, std::string_view caption, std::string_view href) {
  body_ += "<figure>\n" + inlineSvg(svg);
  if (!caption.empty() || !href.empty())
    body_ += "<figcaption>" + xmlEscape(caption) +
             (href.empty() ? std::string() : std::string(caption.empty() ? "" : " ") + viewerLink(href)) + "</figcaption>\n";
  body_ += "</figure>\n";
  return *this;
}

HtmlReport& HtmlReport::gallery(const std::vector<HtmlFigure>& figures, std::string_view id) {
  body_ += "<div class=\"gallery\"" + (id.empty() ? std::string() : " id=\"" + xmlEscape(id) + "\"") + ">\n";
  for (const HtmlFigure& f : figures) figure(f.svg, f.caption, f.href);
  body_ += "</div>\n";
  return *this;
}

HtmlReport& HtmlReport::link(std::string_view href, std::string_view text) {
  const std::string h(href);
  const auto colon = h.find(':');
  const auto slash = h.find('/');
  if (h.rfind("//", 0) == 0 || (colon != std::string::npos && (slash == std::string::npos || colon < slash)))
    throw std::invalid_argument("HtmlReport::link: expected a relative path or #anchor (the page is self-contained), got '" +
                                h + "'");
  body_ += "<p><a href=\"" + xmlEscape(href) + "\">" + xmlEscape(text) + "</a></p>\n";
  return *this;
}

HtmlReport& HtmlReport::preformatted(std::string_view text) {
  body_ += "<pre>" + xmlEscape(text) + "</pre>\n";
  return *this;
}

HtmlReport& HtmlReport::html(std::string_view markup) {
  body_ += std::string(markup) + "\n";
  return *this;
}

std::string HtmlReport::str() const {
  std::string s = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  s += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  s += "<title>" + xmlEscape(title_) + "</title>\n<style>\n" + kCss + "</style>\n</head>\n<body>\n";
  s += "<h1>" + xmlEscape(title_) + "</h1>\n" + body_ + "</body>\n</html>\n";
  return s;
}

}  // namespace m2r::report
