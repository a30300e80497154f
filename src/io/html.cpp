#include "axisbench/io/html.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "axisbench/core/error.hpp"

namespace axisbench::io {
namespace {

constexpr const char* kStyle = R"(
body { font: 15px/1.45 system-ui, sans-serif; color: #1e1e1e; margin: 24px auto; max-width: 1100px; padding: 0 16px; }
h1 { font-size: 24px; margin: 0 0 12px; }
h2 { font-size: 19px; margin: 28px 0 8px; border-bottom: 1px solid #ddd; padding-bottom: 4px; }
h3 { font-size: 16px; margin: 18px 0 6px; }
table { border-collapse: collapse; margin: 8px 0 12px; }
th, td { border: 1px solid #d4d4d4; padding: 3px 9px; text-align: left; vertical-align: top; }
th { background: #f2f2f2; }
dl.kv { display: grid; grid-template-columns: max-content auto; gap: 2px 16px; margin: 8px 0; }
dl.kv dt { font-weight: 600; } dl.kv dd { margin: 0; word-break: break-word; }
.headline { display: flex; align-items: baseline; gap: 16px; margin: 8px 0 16px; }
.headline .figure { font-size: 44px; font-weight: 700; }
.headline .caption { font-size: 17px; color: #444; }
figure { display: inline-block; margin: 8px 16px 8px 0; vertical-align: top; }
figure img, figure video { max-width: 100%; border: 1px solid #ddd; }
figcaption { font-size: 13px; color: #444; }
.banner { padding: 8px 12px; margin: 8px 0 12px; border-radius: 4px; font-weight: 600; }
.banner.ok { background: #e3f1e0; border: 1px solid #4c8c4a; }
.banner.warning { background: #fbecd0; border: 1px solid #c0703a; }
pre { background: #f6f6f6; padding: 8px; overflow-x: auto; }
svg text { font: 12px system-ui, sans-serif; fill: #1e1e1e; }
)";

// Writes what loaded into the DOM (see html.hpp). Images embedded as data URIs may decode
// after `load`, so each element is settled by its own event or by its state at `load`.
constexpr const char* kScript = R"(
(function () {
  var media = Array.prototype.slice.call(document.querySelectorAll('img, video'));
  var settled = 0;
  function count() {
    var ok = 0, bad = 0;
    media.forEach(function (m) {
      var s = m.getAttribute('data-loaded');
      if (s === 'error') bad++; else if (s) ok++;
    });
    document.body.setAttribute('data-media-total', String(media.length));
    document.body.setAttribute('data-media-loaded', String(ok));
    document.body.setAttribute('data-media-failed', String(bad));
  }
  function mark(m, state) {
    if (m.getAttribute('data-loaded')) return;
    m.setAttribute('data-loaded', state);
    count();
  }
  media.forEach(function (m) {
    if (m.tagName === 'IMG') {
      var done = function () { mark(m, m.naturalWidth > 0 ? m.naturalWidth + 'x' + m.naturalHeight : 'error'); };
      if (m.complete) done(); else { m.addEventListener('load', done); m.addEventListener('error', done); }
    } else {
      var ready = function () { mark(m, m.videoWidth > 0 ? m.videoWidth + 'x' + m.videoHeight : 'error'); };
      var failed = function () { mark(m, 'error'); };
      if (m.readyState >= 2) ready(); else { m.addEventListener('loadeddata', ready); m.addEventListener('error', failed, true); }
    }
  });
  count();
})();
)";

// Escaped text with `code` and **bold** spans.
std::string Inline(std::string_view text) {
  std::string out, escaped = EscapeHtml(text);
  bool code = false, bold = false;
  for (size_t i = 0; i < escaped.size(); ++i) {
    if (escaped[i] == '`') {
      out += code ? "</code>" : "<code>";
      code = !code;
    } else if (!code && escaped.compare(i, 2, "**") == 0) {
      out += bold ? "</strong>" : "<strong>";
      bold = !bold;
      ++i;
    } else {
      out += escaped[i];
    }
  }
  if (code) out += "</code>";
  if (bold) out += "</strong>";
  return out;
}

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

// The cells of a pipe-table row "| a | b |".
std::vector<std::string> Cells(std::string_view row) {
  row = Trim(row);
  if (!row.empty() && row.front() == '|') row.remove_prefix(1);
  if (!row.empty() && row.back() == '|') row.remove_suffix(1);
  std::vector<std::string> cells;
  for (size_t start = 0;;) {
    const size_t bar = row.find('|', start);
    cells.emplace_back(Trim(row.substr(start, bar == std::string_view::npos ? bar : bar - start)));
    if (bar == std::string_view::npos) break;
    start = bar + 1;
  }
  return cells;
}

std::vector<std::string_view> Lines(std::string_view text) {
  std::vector<std::string_view> lines;
  for (size_t start = 0; start <= text.size();) {
    const size_t end = std::min(text.find('\n', start), text.size());
    lines.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  return lines;
}

std::string Number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

}  // namespace

std::string FormatNumber(const char* fmt, double value) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, value);
  return buf;
}

std::string Percent(double fraction) { return FormatNumber("%.1f%%", 100 * fraction); }

std::string EscapeHtml(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string Base64(std::string_view bytes) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 3 <= bytes.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) |
                       (static_cast<unsigned char>(bytes[i + 1]) << 8) |
                       static_cast<unsigned char>(bytes[i + 2]);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  if (const size_t rest = bytes.size() - i; rest > 0) {
    unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    if (rest == 2) v |= static_cast<unsigned char>(bytes[i + 1]) << 8;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += rest == 2 ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

HtmlPage::HtmlPage(std::string title) : title_(std::move(title)) {}

void HtmlPage::Heading(std::string_view text, int level) {
  const std::string tag = "h" + std::to_string(std::clamp(level, 1, 3));
  // An anchor from the text: lower-case letters and digits, other runs as one '-'.
  std::string id;
  for (const char c : text) {
    if (std::isalnum(static_cast<unsigned char>(c))) {
      id += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    } else if (!id.empty() && id.back() != '-') {
      id += '-';
    }
  }
  while (!id.empty() && id.back() == '-') id.pop_back();
  body_ += "<" + tag + " id=\"" + id + "\">" + EscapeHtml(text) + "</" + tag + ">\n";
}

void HtmlPage::Paragraph(std::string_view text) { body_ += "<p>" + EscapeHtml(text) + "</p>\n"; }

void HtmlPage::Banner(std::string_view text, bool warning) {
  body_ += std::string("<div class=\"banner ") + (warning ? "warning" : "ok") + "\">" +
           EscapeHtml(text) + "</div>\n";
}

void HtmlPage::Headline(std::string_view figure, std::string_view caption) {
  body_ += "<div class=\"headline\"><span class=\"figure\">" + EscapeHtml(figure) +
           "</span><span class=\"caption\">" + EscapeHtml(caption) + "</span></div>\n";
}

void HtmlPage::KeyValues(const std::vector<std::pair<std::string, std::string>>& items) {
  body_ += "<dl class=\"kv\">\n";
  for (const auto& [k, v] : items) {
    body_ += "<dt>" + EscapeHtml(k) + "</dt><dd>" + EscapeHtml(v) + "</dd>\n";
  }
  body_ += "</dl>\n";
}

void HtmlPage::Table(const HtmlTable& table) {
  body_ += "<table>\n<tr>";
  for (const auto& h : table.header) body_ += "<th>" + EscapeHtml(h) + "</th>";
  body_ += "</tr>\n";
  for (const auto& row : table.rows) {
    AXB_CHECK(row.size() == table.header.size(), "HtmlPage::Table: a row's length differs");
    body_ += "<tr>";
    for (const auto& c : row) body_ += "<td>" + EscapeHtml(c) + "</td>";
    body_ += "</tr>\n";
  }
  body_ += "</table>\n";
}

void HtmlPage::Bars(std::string_view caption, const std::vector<HtmlBar>& bars) {
  constexpr int kMinLabel = 190, kPlot = 520, kNote = 210, kRow = 26, kBar = 16, kAxis = 22;
  // The label column fits the longest label: 12 px system-ui averages under 7 px a character
  // (capitals up to about 8), so 7.5 px a character and a margin leave room for any of them.
  constexpr double kCharWidth = 7.5;  // px
  constexpr int kLabelMargin = 16;    // px
  size_t longest = 0;
  for (const auto& b : bars) {
    size_t chars = 0;  // code points, not bytes
    for (const unsigned char c : b.label) chars += (c & 0xC0) != 0x80;
    longest = std::max(longest, chars);
  }
  const int kLabel =
      std::max(kMinLabel, kLabelMargin + static_cast<int>(std::ceil(kCharWidth * longest)));
  const int width = kLabel + kPlot + kNote, height = kAxis + kRow * static_cast<int>(bars.size());
  auto x = [&](double v) { return Number(kLabel + kPlot * std::clamp(v, 0.0, 1.0)); };
  std::string svg = "<figure><svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" +
                    std::to_string(width) + "\" height=\"" + std::to_string(height) +
                    "\" role=\"img\" aria-label=\"" + EscapeHtml(caption) + "\">\n";
  for (int t = 0; t <= 4; ++t) {  // grid lines at 0, 25, ..., 100 %
    const std::string gx = x(t / 4.0);
    svg += "<line x1=\"" + gx + "\" y1=\"0\" x2=\"" + gx + "\" y2=\"" +
           std::to_string(height - kAxis) + "\" stroke=\"#ddd\"/>";
    svg += "<text x=\"" + gx + "\" y=\"" + std::to_string(height - 6) +
           "\" text-anchor=\"middle\">" + std::to_string(25 * t) + "%</text>\n";
  }
  for (size_t i = 0; i < bars.size(); ++i) {
    const HtmlBar& b = bars[i];
    const int top = static_cast<int>(i) * kRow + (kRow - kBar) / 2;
    const std::string mid = std::to_string(top + kBar / 2);
    svg += "<text x=\"" + std::to_string(kLabel - 8) + "\" y=\"" + std::to_string(top + kBar - 3) +
           "\" text-anchor=\"end\">" + EscapeHtml(b.label) + "</text>";
    if (!b.empty) {
      svg += "<rect x=\"" + std::to_string(kLabel) + "\" y=\"" + std::to_string(top) +
             "\" width=\"" + Number(kPlot * std::clamp(b.value, 0.0, 1.0)) + "\" height=\"" +
             std::to_string(kBar) + "\" fill=\"" + EscapeHtml(b.colour) + "\"><title>" +
             EscapeHtml(b.label + ": " + Percent(b.value)) + "</title></rect>";
      svg += "<line x1=\"" + x(b.lo) + "\" y1=\"" + mid + "\" x2=\"" + x(b.hi) + "\" y2=\"" +
             mid + "\" stroke=\"#1e1e1e\" stroke-width=\"1.5\"/>";
      for (const double e : {b.lo, b.hi}) {
        svg += "<line x1=\"" + x(e) + "\" y1=\"" + std::to_string(top + 3) + "\" x2=\"" + x(e) +
               "\" y2=\"" + std::to_string(top + kBar - 3) + "\" stroke=\"#1e1e1e\"/>";
      }
    }
    const std::string note = b.empty ? b.note : Percent(b.value) + (b.note.empty() ? "" : "  " + b.note);
    svg += "<text x=\"" + std::to_string(kLabel + kPlot + 8) + "\" y=\"" +
           std::to_string(top + kBar - 3) + "\">" + EscapeHtml(note) + "</text>\n";
  }
  body_ += svg + "</svg><figcaption>" + EscapeHtml(caption) + "</figcaption></figure>\n";
}

void HtmlPage::Image(const std::filesystem::path& png, std::string_view caption) {
  std::ifstream in(png, std::ios::binary);
  if (!in) throw Error(png.string() + ": cannot read the image for the page");
  const std::string bytes((std::istreambuf_iterator<char>(in)), {});
  body_ += "<figure><img alt=\"" + EscapeHtml(caption) + "\" src=\"data:image/png;base64," +
           Base64(bytes) + "\"><figcaption>" + EscapeHtml(caption) + "</figcaption></figure>\n";
}

void HtmlPage::LinkedImage(std::string_view src, std::string_view caption) {
  body_ += "<figure><img alt=\"" + EscapeHtml(caption) + "\" src=\"" + EscapeHtml(src) +
           "\"><figcaption>" + EscapeHtml(caption) + "</figcaption></figure>\n";
}

void HtmlPage::Video(std::string_view src, std::string_view mime_type, std::string_view caption) {
  body_ += "<figure><video controls muted loop preload=\"auto\"><source src=\"" + EscapeHtml(src) +
           "\" type=\"" + EscapeHtml(mime_type) + "\"></video><figcaption>" + EscapeHtml(caption) +
           " (<a href=\"" + EscapeHtml(src) + "\">file</a>)</figcaption></figure>\n";
}

void HtmlPage::Preformatted(std::string_view text) {
  body_ += "<pre>" + EscapeHtml(text) + "</pre>\n";
}

void HtmlPage::Markdown(std::string_view text, const std::filesystem::path& image_dir,
                        const std::filesystem::path& page_dir) {
  const std::vector<std::string_view> lines = Lines(text);
  std::string paragraph;
  auto flush = [&] {
    if (!paragraph.empty()) body_ += "<p>" + Inline(paragraph) + "</p>\n";
    paragraph.clear();
  };
  for (size_t i = 0; i < lines.size(); ++i) {
    const std::string_view line = Trim(lines[i]);
    if (line.empty()) {
      flush();
    } else if (line.starts_with("#")) {
      flush();
      const size_t level = line.find_first_not_of('#');
      const std::string tag = "h" + std::to_string(std::min<size_t>(level, 3));
      body_ += "<" + tag + ">" + Inline(Trim(line.substr(level))) + "</" + tag + ">\n";
    } else if (line.starts_with("|")) {
      flush();
      body_ += "<table>\n<tr>";
      for (const auto& c : Cells(line)) body_ += "<th>" + Inline(c) + "</th>";
      body_ += "</tr>\n";
      if (i + 1 < lines.size() && Trim(lines[i + 1]).starts_with("|") &&
          Trim(lines[i + 1]).find("---") != std::string_view::npos) {
        ++i;  // the separator row
      }
      while (i + 1 < lines.size() && Trim(lines[i + 1]).starts_with("|")) {
        body_ += "<tr>";
        for (const auto& c : Cells(lines[++i])) body_ += "<td>" + Inline(c) + "</td>";
        body_ += "</tr>\n";
      }
      body_ += "</table>\n";
    } else if (line.starts_with("![") && line.ends_with(")") &&
               line.find("](") != std::string_view::npos) {
      flush();
      const size_t mid = line.find("](");
      const std::filesystem::path file =
          image_dir / std::string(line.substr(mid + 2, line.size() - mid - 3));
      if (!std::filesystem::exists(file)) throw Error(file.string() + ": no such image");
      const std::filesystem::path dir = page_dir.empty() ? std::filesystem::path(".") : page_dir;
      LinkedImage(std::filesystem::relative(file, dir).generic_string(), line.substr(2, mid - 2));
    } else {
      if (!paragraph.empty()) paragraph += ' ';
      paragraph += line;
    }
  }
  flush();
}

HtmlPage HtmlPage::FromMarkdown(std::string_view text, const std::filesystem::path& image_dir,
                                const std::filesystem::path& page_dir) {
  std::string title = "summary";
  for (const auto line : Lines(text)) {
    if (Trim(line).starts_with("# ")) {
      title = std::string(Trim(Trim(line).substr(2)));
      text.remove_prefix(static_cast<size_t>(line.data() + line.size() - text.data()));
      break;
    }
    if (!Trim(line).empty()) break;  // the document does not start with a title
  }
  HtmlPage page(title);
  page.Markdown(text, image_dir, page_dir);
  return page;
}

std::string HtmlPage::Document() const {
  return "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
         "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>" +
         EscapeHtml(title_) + "</title>\n<style>" + kStyle + "</style>\n</head>\n<body>\n<h1>" +
         EscapeHtml(title_) + "</h1>\n" + body_ + "<script>" + kScript +
         "</script>\n</body>\n</html>\n";
}

void HtmlPage::Write(const std::filesystem::path& path) const {
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc | std::ios::binary);
    out << Document();
    if (!out) throw Error(tmp.string() + ": cannot write");
  }
  std::filesystem::rename(tmp, path);
}

void WriteMarkdownPage(const std::filesystem::path& md, const std::filesystem::path& html) {
  std::ifstream in(md, std::ios::binary);
  if (!in) throw InputError(md.string() + ": cannot read");
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  HtmlPage::FromMarkdown(text, md.parent_path(), html.parent_path()).Write(html);
}

}  // namespace axisbench::io
