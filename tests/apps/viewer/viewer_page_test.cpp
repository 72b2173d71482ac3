// Tests of the viewer page writer (apps/report/src/viewer_page.cpp): the document's frame, the title's
// escaping, the data embedded as the same JSON with no sequence that would end its <script> element, the
// bundled script inline, and no external URL.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "m2r/report/viewer_page.hpp"

namespace m2r::report {
namespace {

// The text of the element that starts with `open` (up to the next "</script>").
std::string elementText(const std::string& page, const std::string& open) {
  const size_t a = page.find(open);
  if (a == std::string::npos) return "<missing>";
  const size_t b = page.find("</script>", a);
  return page.substr(a + open.size(), b - a - open.size());
}

const char* kDataOpen = "<script type=\"application/json\" id=\"m2r-data\">";

TEST(ViewerPage, BundledScriptIsThreeJsAndTheViewer) {
  const std::string_view js = viewerScript();
  EXPECT_GT(js.size(), 100000u) << "three.js alone is several hundred kB minified";
  EXPECT_NE(js.find("m2rViewer"), std::string_view::npos);
  EXPECT_NE(js.find("m2r-data"), std::string_view::npos);
  EXPECT_EQ(js.find("</script"), std::string_view::npos);
  EXPECT_EQ(js.find("<!--"), std::string_view::npos);
}

TEST(ViewerPage, DocumentHasCharsetEscapedTitleAndTheScriptInline) {
  const std::string page = viewerPageHtml("a <b> & \"c\"", R"({"format":"m2r-view"})");
  EXPECT_EQ(page.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_NE(page.find("<meta charset=\"utf-8\">"), std::string::npos);
  EXPECT_NE(page.find("<title>a &lt;b&gt; &amp; &quot;c&quot;</title>"), std::string::npos) << page.substr(0, 400);
  EXPECT_EQ(page.find("<b>"), std::string::npos);
  const std::string script = elementText(page, "<script>");
  EXPECT_EQ(script, std::string(viewerScript()));
}

TEST(ViewerPage, DataIsTheSameJsonAndCannotEndItsElement) {
  nlohmann::json data = {{"format", "m2r-view"},
                         {"title", "</script><script>alert(1)</script> <!-- <script> </SCRIPT"},
                         {"list", {1.5, "a</b", "<!--x-->"}}};
  const std::string page = viewerPageHtml("t", data.dump());
  const std::string text = elementText(page, kDataOpen);
  EXPECT_EQ(text.find("</"), std::string::npos) << text;
  EXPECT_EQ(text.find("<!--"), std::string::npos) << text;
  EXPECT_EQ(nlohmann::json::parse(text), data) << text;
  // The page holds exactly two </script> end tags: the data's and the script's, none from the data.
  size_t count = 0;
  for (size_t i = page.find("</script>"); i != std::string::npos; i = page.find("</script>", i + 1)) ++count;
  EXPECT_EQ(count, 2u);
}

TEST(ViewerPage, NoExternalUrl) {
  const std::string page = viewerPageHtml("t", "{}");
  for (const char* bad : {"<script src", "<link", "@import", "<iframe", "<img"})
    EXPECT_EQ(page.find(bad), std::string::npos) << bad;
  // URLs inside the bundled script (three.js's comments and error texts) are never fetched; the page's own
  // markup outside it must hold none.
  const std::string markup = page.substr(0, page.find("<script>"));
  EXPECT_EQ(markup.find("http"), std::string::npos) << markup;
}

}  // namespace
}  // namespace m2r::report
