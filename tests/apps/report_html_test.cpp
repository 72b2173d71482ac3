// Tests of the HTML report builder and the shared SVG helpers (apps/report: html_report, svg_common).
#include <gtest/gtest.h>

#include "m2r/report/html_report.hpp"
#include "m2r/report/svg_common.hpp"
#include "m2r/report/svg_plot.hpp"
#include "report_test_xml.hpp"

namespace m2r::report {
namespace {

using test::parseXml;
using test::XmlNode;

HtmlReport samplePage() {
  HtmlReport r("Enumeration <report> & more");
  r.heading("Counts", 2, "counts");
  r.paragraph("a < b && c > d");
  r.keyValues({{"seed", "7"}, {"host", "ci"}});
  HtmlTable t;
  t.id = "counts-table";
  t.caption = "assemblies per level";
  t.header = {"n", "level", "count"};
  t.rows = {{"1", "trees", "1"}, {"2", "trees", "12"}, {"3", "<rings>", "-3.5e2"}};
  r.table(t);
  LinePlot p;
  p.title = "growth";
  p.series = {{"trees", {1, 2, 3}, {1, 12, 200}, "", false, true}};
  r.figure("<?xml version=\"1.0\"?>\n" + drawLinePlot(p), "growth of the counts");
  r.gallery({{drawLinePlot(p), "one"}, {drawLinePlot(p), "two"}}, "pictures");
  r.link("data/counts.json", "the JSON behind this page");
  r.preformatted("m2r enumerate --modules 3 <x>");
  return r;
}

TEST(HtmlReport, IsAWellFormedSelfContainedPage) {
  const std::string html = samplePage().str();
  ASSERT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  const auto root = parseXml(html, /*html=*/true);
  EXPECT_EQ(root->name, "html");
  ASSERT_EQ(root->all("title").size(), 4u);  // the page's and one per inlined SVG
  EXPECT_EQ(root->all("title")[0]->text, "Enumeration <report> & more");
  EXPECT_EQ(root->all("h1").at(0)->text, "Enumeration <report> & more");
  EXPECT_EQ(root->all("p").at(0)->text, "a < b && c > d");
  EXPECT_EQ(root->all("h2").at(0)->attr("id"), "counts");
  // Nothing from outside: no scripts, stylesheets, images or fonts fetched, no absolute URLs; the only
  // "http" is the SVG namespace name.
  EXPECT_TRUE(root->all("script").empty());
  EXPECT_TRUE(root->all("link").empty());
  EXPECT_TRUE(root->all("img").empty());
  for (const XmlNode* e : root->all()) {
    EXPECT_FALSE(e->has("src")) << e->name;
    for (const auto& [k, v] : e->attrs) {
      if (k == "xmlns") continue;
      EXPECT_EQ(v.find("http:"), std::string::npos) << k << "=" << v;
      EXPECT_EQ(v.find("https:"), std::string::npos) << k << "=" << v;
    }
  }
  EXPECT_EQ(html.find("url("), std::string::npos);
  EXPECT_EQ(html.find("@import"), std::string::npos);
  EXPECT_EQ(root->all("style").size(), 1u);
  EXPECT_EQ(html.find("<?xml"), std::string::npos);  // declarations of inlined SVGs are stripped
}

TEST(HtmlReport, TablesKeepTheirShapeAndAlignNumbers) {
  const auto root = parseXml(samplePage().str(), true);
  const auto tables = root->all("table");
  ASSERT_EQ(tables.size(), 1u);
  EXPECT_EQ(tables[0]->attr("id"), "counts-table");
  EXPECT_EQ(tables[0]->all("caption").at(0)->text, "assemblies per level");
  EXPECT_EQ(tables[0]->all("th").size(), 3u);
  const auto rows = tables[0]->all("tbody").at(0)->all("tr");
  ASSERT_EQ(rows.size(), 3u);
  for (const XmlNode* r : rows) EXPECT_EQ(r->all("td").size(), 3u);
  EXPECT_EQ(rows[2]->all("td")[1]->text, "<rings>");
  EXPECT_TRUE(rows[2]->all("td")[0]->hasClass("num"));
  EXPECT_FALSE(rows[2]->all("td")[1]->hasClass("num"));
  EXPECT_TRUE(rows[2]->all("td")[2]->hasClass("num"));  // "-3.5e2" is a number
  // Pictures: one figure + a gallery of two, each an inline <svg> with its caption.
  EXPECT_EQ(root->all("svg").size(), 3u);
  EXPECT_EQ(root->all("figcaption").size(), 3u);
  int gallery = 0;
  for (const XmlNode* d : root->withClass("div", "gallery")) gallery += static_cast<int>(d->all("svg").size());
  EXPECT_EQ(gallery, 2);
  EXPECT_EQ(root->all("a").at(0)->attr("href"), "data/counts.json");
}

TEST(HtmlReport, RefusesWhatWouldBreakThePage) {
  HtmlReport r("x");
  EXPECT_THROW(r.link("https://example.org/x.js", "remote"), std::invalid_argument);
  EXPECT_THROW(r.link("//cdn/x", "remote"), std::invalid_argument);
  EXPECT_THROW(r.link("file:/etc/passwd", "local file"), std::invalid_argument);
  EXPECT_NO_THROW(r.link("#counts", "anchor"));
  EXPECT_NO_THROW(r.link("plots/a:b.svg", "colon after a slash is a path"));
  HtmlTable bad;
  bad.header = {"a", "b"};
  bad.rows = {{"1"}};
  EXPECT_THROW(r.table(bad), std::invalid_argument);
  EXPECT_THROW(r.heading("h", 7), std::invalid_argument);
}

TEST(SvgCommon, EscapingColoursAndNumbers) {
  EXPECT_EQ(xmlEscape("<a href=\"x\">&'</a>"), "&lt;a href=&quot;x&quot;&gt;&amp;&#39;&lt;/a&gt;");
  EXPECT_EQ(formatNumber(-0.0001, 2), "0");
  EXPECT_EQ(formatNumber(1.5, 3), "1.5");
  EXPECT_EQ(formatNumber(2.0, 2), "2");
  EXPECT_EQ(formatNumber(-12.345, 1), "-12.3");
  const Rgb c = Rgb::fromHex("#1f77b4");
  EXPECT_EQ(c.hex(), "#1f77b4");
  EXPECT_EQ(c.scaled(0).hex(), "#000000");
  EXPECT_EQ(c.mixed(Rgb{1, 1, 1}, 1).hex(), "#ffffff");
  EXPECT_THROW(Rgb::fromHex("1f77b4"), std::invalid_argument);
  EXPECT_THROW(Rgb::fromHex("#1f77bz"), std::invalid_argument);
  // Palette colours are pairwise distinguishable (RGB distance) for the first 24 modules.
  for (int i = 0; i < 24; ++i)
    for (int j = i + 1; j < 24; ++j) {
      const Rgb a = paletteColor(i), b = paletteColor(j);
      const double d = std::sqrt((a.r - b.r) * (a.r - b.r) + (a.g - b.g) * (a.g - b.g) + (a.b - b.b) * (a.b - b.b));
      EXPECT_GT(d, 0.05) << i << " vs " << j << ": " << a.hex() << " " << b.hex();
    }
}

}  // namespace
}  // namespace m2r::report
