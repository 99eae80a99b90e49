// The report page's renderers (report_page.h): escaping, base64 against RFC 4648's vectors
// and coreutils base64(1) as the decoder, the Markdown subset, refusals.
#include "fhc/plot/report_page.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <string>

#include "fhc/core/status.h"
#include "fhc/plot/markup.h"

namespace fhc::plot {
namespace {

TEST(ReportPage, EscapeMarkupEscapesEveryMarkupCharacter) {
  EXPECT_EQ(EscapeMarkup("a<b>&\"c'"), "a&lt;b&gt;&amp;&quot;c&#39;");
  EXPECT_EQ(EscapeMarkup("ε = 3 mm"), "ε = 3 mm");  // UTF-8 passes through
  // XML 1.0 allows no control characters but tab and newline (SVG figures use it too).
  EXPECT_EQ(EscapeMarkup(std::string("a\x01"
                                     "b\tc\nd\x1f",
                                     8)),
            "a b\tc\nd ");
}

TEST(ReportPage, Base64MatchesRfc4648Vectors) {
  // RFC 4648 §10.
  EXPECT_EQ(Base64(""), "");
  EXPECT_EQ(Base64("f"), "Zg==");
  EXPECT_EQ(Base64("fo"), "Zm8=");
  EXPECT_EQ(Base64("foo"), "Zm9v");
  EXPECT_EQ(Base64("foob"), "Zm9vYg==");
  EXPECT_EQ(Base64("fooba"), "Zm9vYmE=");
  EXPECT_EQ(Base64("foobar"), "Zm9vYmFy");
}

TEST(ReportPage, Base64DecodesWithCoreutilsToEveryByte) {
  std::string bytes;
  for (int i = 0; i < 256 * 3 + 1; ++i) bytes += static_cast<char>((i * 37 + 11) & 0xff);
  const std::string dir = testing::TempDir();
  const std::string in = dir + "/report_page_b64.txt", out = dir + "/report_page_b64.bin";
  std::ofstream(in) << Base64(bytes);
  ASSERT_EQ(std::system(("base64 -d " + in + " > " + out).c_str()), 0);
  std::ifstream decoded(out, std::ios::binary);
  const std::string back((std::istreambuf_iterator<char>(decoded)), {});
  EXPECT_EQ(back, bytes);
}

ReportPage SamplePage() {
  ReportPage page;
  page.title = "fhc <report>";
  page.summary = {"Captured session a&b."};
  ReportTable t;
  t.title = "Claims";
  t.header = {"session", "value"};
  t.rows = {{"<script>alert(1)</script>", "1 | 2"}};
  page.tables.push_back(t);
  page.tuning_title = "Tuning";
  page.tuning_markdown = "# fhc-tune report\n\nWeights `w`.\n\n| a | b |\n|---|---|\n| 1 | <x> |\n";
  page.figures.push_back({"fig01",
                          "<?xml version=\"1.0\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" "
                          "width=\"10\" height=\"10\"></svg>\n",
                          "figures/fig01.png"});
  page.provenance = {{"fhc version", "1.0"}, {"git commit", "abc"}};
  page.configs = {{std::string(64, 'a'), "configs/control.yaml"}};
  page.commands = {"fhc-capture --out 'x y'"};
  return page;
}

TEST(ReportPage, HtmlEscapesInputsAndInlinesFiguresAsDataUris) {
  const std::string html = RenderReportHtml(SamplePage());
  EXPECT_EQ(html.find("<script>alert"), std::string::npos);
  EXPECT_NE(html.find("&lt;script&gt;alert(1)&lt;/script&gt;"), std::string::npos);
  EXPECT_NE(html.find("<title>fhc &lt;report&gt;</title>"), std::string::npos);
  EXPECT_NE(html.find("<img alt=\"fig01\" src=\"data:image/svg+xml;base64," +
                      Base64(SamplePage().figures[0].svg) + "\">"),
            std::string::npos);
  // The tuning report's Markdown: heading shifted under the h2, table cells escaped.
  EXPECT_NE(html.find("<h3>fhc-tune report</h3>"), std::string::npos);
  EXPECT_NE(html.find("<td>&lt;x&gt;</td>"), std::string::npos);
  EXPECT_NE(html.find("Weights <code>w</code>."), std::string::npos);
  EXPECT_NE(html.find("<pre>fhc-capture --out &#39;x y&#39;\n</pre>"), std::string::npos);
  EXPECT_EQ(html.find("<div class=\"warning\">"), std::string::npos);
  // No reference to another file: every src is data:, every href an anchor.
  for (std::size_t at = html.find("src=\""); at != std::string::npos;
       at = html.find("src=\"", at + 1)) {
    EXPECT_EQ(html.compare(at, 10, "src=\"data:"), 0);
  }
  for (std::size_t at = html.find("href=\""); at != std::string::npos;
       at = html.find("href=\"", at + 1)) {
    EXPECT_EQ(html.compare(at, 7, "href=\"#"), 0);
  }
}

TEST(ReportPage, WarningsAreMarkedAtTheTop) {
  ReportPage page = SamplePage();
  page.warnings = {"sweep run <3> not complete"};
  const std::string html = RenderReportHtml(page);
  const std::size_t box = html.find("<div class=\"warning\">");
  ASSERT_NE(box, std::string::npos);
  EXPECT_LT(box, html.find("<h2"));
  EXPECT_NE(html.find("sweep run &lt;3&gt; not complete"), std::string::npos);
  EXPECT_NE(RenderReportMarkdown(page).find("**Not trustworthy as it stands:**"),
            std::string::npos);
}

TEST(ReportPage, MarkdownLinksPngsAndEscapesPipes) {
  const std::string md = RenderReportMarkdown(SamplePage());
  EXPECT_NE(md.find("![fig01](figures/fig01.png)"), std::string::npos);
  EXPECT_NE(md.find("| 1 \\| 2 |"), std::string::npos);
  EXPECT_NE(md.find("### fhc-tune report"), std::string::npos);
  EXPECT_NE(md.find("- `" + std::string(64, 'a') + "` configs/control.yaml"), std::string::npos);
}

TEST(ReportPage, RefusesRaggedTablesAndNonSvgFigures) {
  ReportPage page = SamplePage();
  page.tables[0].rows.push_back({"only one cell"});
  EXPECT_THROW(RenderReportHtml(page), Error);
  EXPECT_THROW(RenderReportMarkdown(page), Error);
  page = SamplePage();
  page.figures[0].svg = "\x89PNG...";
  try {
    RenderReportHtml(page);
    FAIL() << "a PNG accepted as SVG";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kDataError);
  }
}

TEST(ReportPage, MarkdownToHtmlSubset) {
  EXPECT_EQ(
      MarkdownToHtml("## A & B\ntext\nmore\n\n| x |\n|---|\n| 1 |\n", 0),
      "<h2>A &amp; "
      "B</h2>\n<p>text\nmore</p>\n<table>\n<tr><th>x</th></tr>\n<tr><td>1</td></tr>\n</table>\n");
  EXPECT_EQ(MarkdownToHtml("###### deep", 3), "<h6>deep</h6>\n");
}

}  // namespace
}  // namespace fhc::plot
