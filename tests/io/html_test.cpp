#include "axisbench/io/html.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "axisbench/core/error.hpp"
#include "axisbench/io/heatmap.hpp"

namespace axisbench::io {
namespace {

namespace fs = std::filesystem;

size_t Count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(EscapeHtml, ReplacesEveryCharacterThatCouldOpenMarkup) {
  EXPECT_EQ(EscapeHtml("a<b>&\"c\"'d'"), "a&lt;b&gt;&amp;&quot;c&quot;&#39;d&#39;");
  EXPECT_EQ(EscapeHtml("plain text, 75%"), "plain text, 75%");
  EXPECT_EQ(EscapeHtml(""), "");
}

TEST(Base64, MatchesRfc4648TestVectors) {
  // RFC 4648 section 10.
  EXPECT_EQ(Base64(""), "");
  EXPECT_EQ(Base64("f"), "Zg==");
  EXPECT_EQ(Base64("fo"), "Zm8=");
  EXPECT_EQ(Base64("foo"), "Zm9v");
  EXPECT_EQ(Base64("foob"), "Zm9vYg==");
  EXPECT_EQ(Base64("fooba"), "Zm9vYmE=");
  EXPECT_EQ(Base64("foobar"), "Zm9vYmFy");
  EXPECT_EQ(Base64(std::string("\xff\x00\xfe", 3)), "/wD+");
}

TEST(HtmlPage, EscapesAllTextItIsGiven) {
  const std::string evil = "<script>alert('x')</script>";
  HtmlPage page(evil);
  page.Heading(evil);
  page.Paragraph(evil);
  page.Headline(evil, evil);
  page.KeyValues({{evil, evil}});
  page.Table({{evil}, {{evil}}});
  page.Bars(evil, {{evil, 0.5, 0.4, 0.6, evil, false, evil}});
  page.Video(evil, "video/mp4", evil);
  page.Preformatted(evil);
  page.Banner(evil, true);
  const std::string doc = page.Document();
  // The page's own script is the only one.
  EXPECT_EQ(Count(doc, "<script>"), 1u);
  EXPECT_EQ(Count(doc, "alert('x')"), 0u);
  EXPECT_GE(Count(doc, "&lt;script&gt;alert(&#39;x&#39;)&lt;/script&gt;"), 14u);
  EXPECT_EQ(Count(doc, "<div class=\"banner warning\">"), 1u);
}

TEST(HtmlPage, TableRowsMustMatchTheHeader) {
  HtmlPage page("t");
  EXPECT_THROW(page.Table({{"a", "b"}, {{"only one"}}}), InternalError);
}

TEST(HtmlPage, EmbedsImagesAndWritesAtomically) {
  const fs::path dir = fs::temp_directory_path() / ("axb_html_" + std::to_string(getpid()));
  fs::create_directories(dir);
  HeatmapSpec h;
  h.cells = {{Eigen::Vector2d(0.3, -0.1), Eigen::Vector2d(0.4, 0.0), 0.5, 2}};
  WriteHeatmap(h, dir / "h.png");
  std::ifstream png(dir / "h.png", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(png)), {});

  HtmlPage page("report");
  page.Image(dir / "h.png", "a heatmap");
  page.Write(dir / "page.html");
  std::ifstream in(dir / "page.html");
  const std::string doc((std::istreambuf_iterator<char>(in)), {});
  EXPECT_NE(doc.find("src=\"data:image/png;base64," + Base64(bytes) + "\""), std::string::npos);
  // Nothing to fetch: the only URL is the SVG namespace (none here: no chart).
  EXPECT_EQ(Count(doc, "http"), Count(doc, "xmlns=\"http://www.w3.org/2000/svg\""));
  EXPECT_FALSE(fs::exists(dir / "page.html.tmp"));
  EXPECT_THROW(page.Image(dir / "missing.png", "x"), Error);
  fs::remove_all(dir);
}

TEST(HtmlPage, RendersTheMarkdownOfASummary) {
  const fs::path dir = fs::temp_directory_path() / ("axb_md_" + std::to_string(getpid()));
  fs::create_directories(dir);
  HeatmapSpec h;
  h.cells = {{Eigen::Vector2d(0.3, -0.1), Eigen::Vector2d(0.4, 0.0), 1.0, 1}};
  WriteHeatmap(h, dir / "fig.png");
  const std::string md =
      "# Study <1>\n\nSome `code` and **bold** text\nwrapped.\n\n## Table\n\n"
      "| policy | rate |\n| --- | --- |\n| a<b | 50% |\n| c | 75% |\n\n"
      "![heatmap & more](fig.png)\n";
  const std::string doc = HtmlPage::FromMarkdown(md, dir, dir).Document();
  EXPECT_NE(doc.find("<title>Study &lt;1&gt;</title>"), std::string::npos);
  EXPECT_EQ(Count(doc, "<h1>"), 1u);  // the title, not repeated
  EXPECT_NE(doc.find("<p>Some <code>code</code> and <strong>bold</strong> text wrapped.</p>"),
            std::string::npos)
      << doc;
  EXPECT_NE(doc.find("<h2>Table</h2>"), std::string::npos);
  EXPECT_NE(doc.find("<tr><th>policy</th><th>rate</th></tr>"), std::string::npos);
  EXPECT_NE(doc.find("<tr><td>a&lt;b</td><td>50%</td></tr>"), std::string::npos);
  EXPECT_EQ(Count(doc, "<tr>"), 3u);  // the separator row is not a row
  EXPECT_NE(doc.find("<img alt=\"heatmap &amp; more\" src=\"fig.png\">"), std::string::npos);
  // Linked relative to the page's folder.
  const std::string below = HtmlPage::FromMarkdown(md, dir, dir / "pages").Document();
  EXPECT_NE(below.find("src=\"../fig.png\""), std::string::npos);
  EXPECT_THROW(HtmlPage::FromMarkdown("![x](missing.png)\n", dir, dir), Error);
  EXPECT_THROW(WriteMarkdownPage(dir / "missing.md", dir / "x.html"), InputError);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace axisbench::io
