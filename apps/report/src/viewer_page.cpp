#include "m2r/report/viewer_page.hpp"

#include "m2r/report/svg_common.hpp"

namespace m2r::report {

namespace {

const char* kViewerCss = R"(html,body{margin:0;height:100%;overflow:hidden;background:#f4f5f7;color:#1d1d1d;
font-family:"DejaVu Sans",Helvetica,Arial,sans-serif;font-size:13px}
#m2r-root{position:absolute;inset:0}
)";

// In a <script> element the HTML parser ends the element at "</script", and after "<!--" followed by
// "<script" it no longer does: write every "</" as "<\/" and every "<!--" as "\u003c!--". In JSON "<" occurs
// only inside strings, where "\/" and "\u003c" are escapes of "/" and "<": the text stays the same JSON value.
std::string scriptSafeJson(const std::string& json) {
  std::string out;
  out.reserve(json.size() + json.size() / 64);
  for (size_t i = 0; i < json.size(); ++i) {
    if (json.compare(i, 4, "<!--") == 0) {
      out += "\\u003c";
      continue;
    }
    out += json[i];
    if (json[i] == '<' && i + 1 < json.size() && json[i + 1] == '/') out += '\\';
  }
  return out;
}

}  // namespace

std::string viewerPageHtml(const std::string& title, const std::string& data_json) {
  const std::string_view script = viewerScript();
  std::string s;
  s.reserve(script.size() + data_json.size() + 1024);
  s += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  s += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  s += "<title>" + xmlEscape(title) + "</title>\n<style>\n" + kViewerCss + "</style>\n</head>\n<body>\n";
  s += "<div id=\"m2r-root\"></div>\n";
  s += "<script type=\"application/json\" id=\"m2r-data\">" + scriptSafeJson(data_json) + "</script>\n";
  s += "<script>";
  s += script;
  s += "</script>\n</body>\n</html>\n";
  return s;
}

}  // namespace m2r::report
