// The reproduction's report page (report_page.h): HTML and Markdown from one model.
#include "fhc/plot/report_page.h"

#include <algorithm>
#include <sstream>

#include "fhc/core/status.h"
#include "fhc/plot/markup.h"

namespace fhc::plot {
namespace {

void CheckTable(const ReportTable& t) {
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    if (t.rows[r].size() != t.header.size()) {
      throw Error(ExitCode::kDataError,
                  "report table '" + t.title + "': row " + std::to_string(r + 1) + " has " +
                      std::to_string(t.rows[r].size()) + " cells, the header " +
                      std::to_string(t.header.size()));
    }
  }
}

// An SVG file's text without its XML declaration; it must hold an <svg> element.
void CheckSvg(const ReportFigure& f) {
  if (f.svg.find("<svg") == std::string::npos || f.svg.find("</svg>") == std::string::npos) {
    throw Error(ExitCode::kDataError, "figure '" + f.stem + "' is not an SVG document");
  }
}

std::string Anchor(std::string_view title) {
  std::string id;
  for (const char c : title) {
    const auto u = static_cast<unsigned char>(c);
    if ((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9')) {
      id += c;
    } else if (c >= 'A' && c <= 'Z') {
      id += static_cast<char>(c - 'A' + 'a');
    } else if (u < 0x80 && !id.empty() && id.back() != '-') {
      id += '-';
    }
  }
  while (!id.empty() && id.back() == '-') id.pop_back();
  return id.empty() ? "section" : id;
}

// `code` spans of one line of Markdown text, the rest escaped.
std::string InlineMarkdown(std::string_view line) {
  std::string out;
  bool code = false;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= line.size(); ++i) {
    if (i == line.size() || line[i] == '`') {
      out += EscapeMarkup(line.substr(start, i - start));
      if (i < line.size()) out += code ? "</code>" : "<code>";
      code = i < line.size() ? !code : code;
      start = i + 1;
    }
  }
  if (code) out += "</code>";
  return out;
}

std::vector<std::string> SplitRow(std::string_view line) {
  std::vector<std::string> cells;
  std::string_view s = line;
  if (!s.empty() && s.front() == '|') s.remove_prefix(1);
  if (!s.empty() && s.back() == '|') s.remove_suffix(1);
  std::string cell;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '\\' && i + 1 < s.size() && s[i + 1] == '|') {
      cell += '|';
      ++i;
    } else if (s[i] == '|') {
      cells.push_back(cell);
      cell.clear();
    } else {
      cell += s[i];
    }
  }
  cells.push_back(cell);
  for (std::string& c : cells) {
    const auto b = c.find_first_not_of(' ');
    const auto e = c.find_last_not_of(' ');
    c = b == std::string::npos ? "" : c.substr(b, e - b + 1);
  }
  return cells;
}

bool IsSeparatorRow(std::string_view line) {
  return line.size() >= 3 && line.front() == '|' &&
         line.find_first_not_of("|-: ") == std::string_view::npos;
}

std::string MdCell(std::string_view text) {
  std::string out;
  for (const char c : text) {
    if (c == '|') {
      out += "\\|";
    } else if (c == '\n') {
      out += ' ';
    } else {
      out += c;
    }
  }
  return out;
}

constexpr const char* kStyle =
    "body{font-family:'DejaVu Sans',Verdana,sans-serif;max-width:1200px;margin:1em auto;"
    "padding:0 1em;color:#222;line-height:1.4}"
    "table{border-collapse:collapse;margin:0.5em 0 1em;font-size:0.9em}"
    "th,td{border:1px solid #bbb;padding:2px 6px;text-align:right}"
    "th{background:#eee}td:first-child,th:first-child{text-align:left}"
    "figure{margin:1em 0;border-top:1px solid #ddd;padding-top:0.5em}"
    "figure img{max-width:100%;height:auto;display:block}"
    "figcaption{font-family:monospace;color:#555}"
    ".warning{border:2px solid #c00;background:#fee;padding:0.5em 1em}"
    "pre{background:#f4f4f4;padding:0.5em;overflow-x:auto;white-space:pre-wrap}"
    "code{background:#f4f4f4}";

// Counts the figures that decoded (naturalWidth > 0) and the script errors, as attributes
// of <html> (data-figures, data-figures-loaded, data-errors) that a headless browser's DOM
// dump shows; the page's own content does not depend on it.
constexpr const char* kCheckScript =
    "<script>\n"
    "(function(){var errors=0;window.addEventListener('error',function(){errors++;"
    "document.documentElement.setAttribute('data-errors',String(errors));},true);\n"
    "document.documentElement.setAttribute('data-errors','0');\n"
    "window.addEventListener('load',function(){var imgs=document.querySelectorAll('figure img');"
    "var ok=0;for(var i=0;i<imgs.length;i++){var r=imgs[i].getBoundingClientRect();"
    "if(imgs[i].complete&&imgs[i].naturalWidth>0&&r.width>0&&r.height>0)ok++;}"
    "var h=document.documentElement;h.setAttribute('data-figures',String(imgs.length));"
    "h.setAttribute('data-figures-loaded',String(ok));});})();\n"
    "</script>\n";

}  // namespace

std::string Base64(std::string_view bytes) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 3 <= bytes.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) |
                       (static_cast<unsigned char>(bytes[i + 1]) << 8) |
                       static_cast<unsigned char>(bytes[i + 2]);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  const std::size_t rest = bytes.size() - i;
  if (rest > 0) {
    unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    if (rest == 2) v |= static_cast<unsigned char>(bytes[i + 1]) << 8;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += rest == 2 ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

std::string MarkdownToHtml(std::string_view markdown, int heading_shift) {
  std::vector<std::string_view> lines;
  for (std::size_t start = 0; start <= markdown.size();) {
    const std::size_t end = std::min(markdown.find('\n', start), markdown.size());
    lines.push_back(markdown.substr(start, end - start));
    start = end + 1;
  }
  std::string out;
  std::string paragraph;
  const auto flush = [&] {
    if (!paragraph.empty()) out += "<p>" + paragraph + "</p>\n";
    paragraph.clear();
  };
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const std::string_view line = lines[i];
    if (line.find_first_not_of(' ') == std::string_view::npos) {
      flush();
    } else if (line.front() == '#') {
      flush();
      const std::size_t level = line.find_first_not_of('#');
      const std::size_t n = std::min<std::size_t>(
          6, (level == std::string_view::npos ? line.size() : level) + heading_shift);
      std::string_view text = line.substr(std::min(line.size(), level));
      while (!text.empty() && text.front() == ' ') text.remove_prefix(1);
      const std::string tag = "h" + std::to_string(n);
      out += "<" + tag + ">" + InlineMarkdown(text) + "</" + tag + ">\n";
    } else if (line.front() == '|') {
      flush();
      std::vector<std::string> header = SplitRow(line);
      std::size_t j = i + 1;
      const bool has_header = j < lines.size() && IsSeparatorRow(lines[j]);
      out += "<table>\n";
      if (has_header) {
        out += "<tr>";
        for (const std::string& c : header) out += "<th>" + InlineMarkdown(c) + "</th>";
        out += "</tr>\n";
        ++j;
      } else {
        j = i;
      }
      for (; j < lines.size() && !lines[j].empty() && lines[j].front() == '|'; ++j) {
        out += "<tr>";
        for (const std::string& c : SplitRow(lines[j])) out += "<td>" + InlineMarkdown(c) + "</td>";
        out += "</tr>\n";
      }
      out += "</table>\n";
      i = j - 1;
    } else {
      paragraph += (paragraph.empty() ? "" : "\n") + InlineMarkdown(line);
    }
  }
  flush();
  return out;
}

std::string RenderReportHtml(const ReportPage& page) {
  for (const ReportTable& t : page.tables) CheckTable(t);
  for (const ReportFigure& f : page.figures) CheckSvg(f);
  std::ostringstream os;
  os << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
     << "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; "
        "img-src data:; style-src 'unsafe-inline'; script-src 'unsafe-inline'\">\n"
     << "<title>" << EscapeMarkup(page.title) << "</title>\n<style>" << kStyle << "</style>\n"
     << "</head>\n<body>\n<h1>" << EscapeMarkup(page.title) << "</h1>\n";
  for (const std::string& p : page.summary) os << "<p>" << EscapeMarkup(p) << "</p>\n";
  if (!page.warnings.empty()) {
    os << "<div class=\"warning\"><strong>Not trustworthy as it stands:</strong><ul>\n";
    for (const std::string& w : page.warnings) os << "<li>" << EscapeMarkup(w) << "</li>\n";
    os << "</ul></div>\n";
  }
  // Contents.
  os << "<nav><ul>\n";
  for (const ReportTable& t : page.tables) {
    os << "<li><a href=\"#" << Anchor(t.title) << "\">" << EscapeMarkup(t.title) << "</a></li>\n";
  }
  if (!page.tuning_title.empty()) {
    os << "<li><a href=\"#" << Anchor(page.tuning_title) << "\">" << EscapeMarkup(page.tuning_title)
       << "</a></li>\n";
  }
  os << "<li><a href=\"#figures\">Figures (" << page.figures.size() << ")</a></li>\n"
     << "<li><a href=\"#provenance\">Provenance</a></li>\n</ul></nav>\n";
  for (const ReportTable& t : page.tables) {
    os << "<h2 id=\"" << Anchor(t.title) << "\">" << EscapeMarkup(t.title) << "</h2>\n";
    if (!t.note.empty()) os << "<p>" << EscapeMarkup(t.note) << "</p>\n";
    os << "<table>\n<tr>";
    for (const std::string& h : t.header) os << "<th>" << EscapeMarkup(h) << "</th>";
    os << "</tr>\n";
    for (const auto& row : t.rows) {
      os << "<tr>";
      for (const std::string& c : row) os << "<td>" << EscapeMarkup(c) << "</td>";
      os << "</tr>\n";
    }
    os << "</table>\n";
  }
  if (!page.tuning_title.empty()) {
    os << "<h2 id=\"" << Anchor(page.tuning_title) << "\">" << EscapeMarkup(page.tuning_title)
       << "</h2>\n"
       << MarkdownToHtml(page.tuning_markdown, 2);
  }
  os << "<h2 id=\"figures\">Figures</h2>\n";
  for (const ReportFigure& f : page.figures) {
    os << "<figure id=\"fig-" << EscapeMarkup(f.stem) << "\"><img alt=\"" << EscapeMarkup(f.stem)
       << "\" src=\"data:image/svg+xml;base64," << Base64(f.svg) << "\"><figcaption>"
       << EscapeMarkup(f.stem) << "</figcaption></figure>\n";
  }
  os << "<h2 id=\"provenance\">Provenance</h2>\n<table>\n";
  for (const auto& [k, v] : page.provenance) {
    os << "<tr><th>" << EscapeMarkup(k) << "</th><td>" << EscapeMarkup(v) << "</td></tr>\n";
  }
  os << "</table>\n<h3>Config files "
        "(SHA-256)</h3>\n<table>\n<tr><th>path</th><th>SHA-256</th></tr>\n";
  for (const auto& [sha, path] : page.configs) {
    os << "<tr><td>" << EscapeMarkup(path) << "</td><td><code>" << EscapeMarkup(sha)
       << "</code></td></tr>\n";
  }
  os << "</table>\n<h3>Commands, in the order they ran</h3>\n<pre>";
  for (const std::string& c : page.commands) os << EscapeMarkup(c) << "\n";
  os << "</pre>\n" << kCheckScript << "</body>\n</html>\n";
  return os.str();
}

std::string RenderReportMarkdown(const ReportPage& page) {
  for (const ReportTable& t : page.tables) CheckTable(t);
  std::ostringstream os;
  os << "# " << page.title << "\n\n";
  for (const std::string& p : page.summary) os << p << "\n\n";
  if (!page.warnings.empty()) {
    os << "**Not trustworthy as it stands:**\n\n";
    for (const std::string& w : page.warnings) os << "- " << w << "\n";
    os << "\n";
  }
  for (const ReportTable& t : page.tables) {
    os << "## " << t.title << "\n\n";
    if (!t.note.empty()) os << t.note << "\n\n";
    os << "|";
    for (const std::string& h : t.header) os << " " << MdCell(h) << " |";
    os << "\n|";
    for (std::size_t i = 0; i < t.header.size(); ++i) os << "---|";
    os << "\n";
    for (const auto& row : t.rows) {
      os << "|";
      for (const std::string& c : row) os << " " << MdCell(c) << " |";
      os << "\n";
    }
    os << "\n";
  }
  if (!page.tuning_title.empty()) {
    os << "## " << page.tuning_title << "\n\n";
    std::istringstream in(page.tuning_markdown);
    for (std::string line; std::getline(in, line);) {
      os << (line.starts_with("#") ? "##" : "") << line << "\n";
    }
    os << "\n";
  }
  os << "## Figures\n\n";
  for (const ReportFigure& f : page.figures) {
    os << "![" << f.stem << "](" << f.png_link << ")\n\n";
  }
  os << "## Provenance\n\n";
  for (const auto& [k, v] : page.provenance) os << "- " << k << ": " << v << "\n";
  os << "\nConfig files (SHA-256):\n\n";
  for (const auto& [sha, path] : page.configs) os << "- `" << sha << "` " << path << "\n";
  os << "\nCommands, in the order they ran:\n\n```\n";
  for (const std::string& c : page.commands) os << c << "\n";
  os << "```\n";
  return os.str();
}

}  // namespace fhc::plot
