// The reproduction's report (scripts/reproduce-paper.sh → fhc-plot report OUT): one model of
// its tables, figures and provenance, rendered as a self-contained HTML page (every figure an
// <img> with a data: URI of its SVG, no network, no other file) and as Markdown (the figures
// as image links to their PNGs). Every string from the inputs is escaped for the target
// (EscapeMarkup, fhc/plot/markup.h; Markdown table cells have their | escaped). lib/commands reads
// OUT's files into a ReportPage; this file only renders.
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace fhc::plot {

struct ReportTable {
  std::string title;                           ///< the section heading
  std::string note;                            ///< one paragraph above the table (may be empty)
  std::vector<std::string> header;             ///< column names
  std::vector<std::vector<std::string>> rows;  ///< each as many cells as the header
};

struct ReportFigure {
  std::string stem;      ///< file stem (fig08_robot1_x_without)
  std::string svg;       ///< the SVG file's text (inlined as a data: URI in HTML)
  std::string png_link;  ///< relative link used by the Markdown report (figures/x.png)
};

struct ReportPage {
  std::string title;
  std::vector<std::string> summary;   ///< paragraphs at the top (what ran, on what)
  std::vector<std::string> warnings;  ///< shown in a marked box at the top (untrustworthy parts)
  std::vector<ReportTable> tables;    ///< claim, sweep, identification: in this order
  std::string tuning_title;
  std::string tuning_markdown;  ///< fhc-tune's report.md (headings demoted under tuning_title)
  std::vector<ReportFigure> figures;
  std::vector<std::pair<std::string, std::string>> provenance;  ///< key, value
  std::vector<std::pair<std::string, std::string>> configs;     ///< SHA-256, path
  std::vector<std::string> commands;                            ///< in the order they ran
};

/// RFC 4648 base64 (with = padding).
std::string Base64(std::string_view bytes);

/// The subset of Markdown fhc's reports write (ATX headings, pipe tables with a |---| row,
/// paragraphs of consecutive lines, `code` spans) as escaped HTML; headings shifted down by
/// `heading_shift` levels (capped at h6).
std::string MarkdownToHtml(std::string_view markdown, int heading_shift);

/// The whole page. Throws fhc::Error(kDataError) when a table row has a different number of
/// cells than its header or a figure's text is not an SVG document.
std::string RenderReportHtml(const ReportPage& page);

/// The same content as Markdown, figures as ![stem](png_link).
std::string RenderReportMarkdown(const ReportPage& page);

}  // namespace fhc::plot
