// The SVG builder and its text helpers.
#include "render/svg_writer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace herd::render::detail {

std::string num(double v, int prec) {
  if (!std::isfinite(v)) return "0";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", prec, v);
  std::string s(buf);
  if (s.find('.') != std::string::npos) {
    while (!s.empty() && s.back() == '0') s.pop_back();
    if (!s.empty() && s.back() == '.') s.pop_back();
  }
  if (s == "-0") s = "0";
  return s;
}

std::string fixed(double v, int prec) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", prec, v);
  return buf;
}

std::string xml_escape(const std::string& s) {
  std::string o;
  o.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    // U+FFFE and U+FFFF (EF BF BE/BF) are not XML characters: shown as U+FFFD, the replacement character.
    if (static_cast<unsigned char>(c) == 0xEF && i + 2 < s.size() && static_cast<unsigned char>(s[i + 1]) == 0xBF &&
        (static_cast<unsigned char>(s[i + 2]) & 0xFE) == 0xBE) {
      o += "\xEF\xBF\xBD";
      i += 2;
      continue;
    }
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      case '\'': o += "&apos;"; break;
      default:
        // Control characters are not allowed in XML 1.0.
        if (static_cast<unsigned char>(c) < 0x20 && c != '\n' && c != '\t') o += ' ';
        else o += c;
    }
  }
  return o;
}

std::string shorten(const std::string& s, std::size_t n) {
  if (s.size() <= n) return s;
  std::size_t cut = n > 3 ? n - 3 : 0;
  while (cut > 0 && (static_cast<unsigned char>(s[cut]) & 0xC0) == 0x80) --cut;
  return s.substr(0, cut) + "...";
}

std::string shorten_front(const std::string& s, std::size_t n) {
  if (s.size() <= n) return s;
  std::size_t from = s.size() - (n > 3 ? n - 3 : 0);
  while (from < s.size() && (static_cast<unsigned char>(s[from]) & 0xC0) == 0x80) ++from;
  return "..." + s.substr(from);
}

double nice_step(double range, double target_count) {
  if (!(range > 0.0) || !std::isfinite(range)) return 1.0;
  const double raw = range / std::max(1.0, target_count);
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / p;
  const double m = f < 1.5 ? 1.0 : f < 3.5 ? 2.0 : f < 7.5 ? 5.0 : 10.0;
  return m * p;
}

std::vector<double> ticks(double lo, double hi, double step, double slack) {
  std::vector<double> out;
  if (!(step > 0.0) || !std::isfinite(lo) || !std::isfinite(hi) || !(hi >= lo)) return out;
  const double first = std::ceil(lo / step);
  const double count = std::floor((hi + slack * step) / step) - first + 1.0;
  if (!std::isfinite(first) || !(count >= 1.0) || count > 200.0) return out;
  for (int i = 0; i < static_cast<int>(count); ++i) out.push_back((first + i) * step);
  return out;
}

int decimals_for(double step) {
  if (step >= 1.0) return 0;
  return std::min(6, static_cast<int>(std::ceil(-std::log10(step) - 1e-9)));
}

std::string axis_name(int axis) { return axis == 0 ? "x" : axis == 1 ? "y" : "z"; }

std::string stroke(const RenderColor& c, double width, const std::string& extra) {
  return std::string("stroke=\"") + c.hex + "\" stroke-width=\"" + num(width, 2) + "\"" +
         (extra.empty() ? "" : " " + extra);
}

std::string fill(const RenderColor& c, const std::string& extra) {
  return std::string("fill=\"") + c.hex + "\"" + (extra.empty() ? "" : " " + extra);
}

void Svg::line(double x1, double y1, double x2, double y2, const std::string& attrs) {
  out_ += "<line x1=\"" + num(x1) + "\" y1=\"" + num(y1) + "\" x2=\"" + num(x2) + "\" y2=\"" + num(y2) + "\" " +
          attrs + "/>\n";
}

void Svg::rect(double x, double y, double w, double h, const std::string& attrs) {
  out_ += "<rect x=\"" + num(x) + "\" y=\"" + num(y) + "\" width=\"" + num(std::max(0.0, w)) + "\" height=\"" +
          num(std::max(0.0, h)) + "\" " + attrs + "/>\n";
}

void Svg::circle(double x, double y, double r, const std::string& attrs) {
  out_ += "<circle cx=\"" + num(x) + "\" cy=\"" + num(y) + "\" r=\"" + num(std::max(0.0, r), 2) + "\" " + attrs +
          "/>\n";
}

void Svg::text(double x, double y, const std::string& s, const std::string& attrs) {
  out_ += "<text x=\"" + num(x) + "\" y=\"" + num(y) + "\"" + (attrs.empty() ? "" : " " + attrs) + ">" +
          xml_escape(s) + "</text>\n";
}

void Svg::polyline(const std::vector<std::array<double, 2>>& pts, const std::string& attrs) {
  if (pts.size() < 2) return;
  std::string d = "M";
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (i == 1) d += "L";
    d += num(pts[i][0]) + " " + num(pts[i][1]) + " ";
  }
  d.pop_back();
  out_ += "<path d=\"" + d + "\" fill=\"none\" " + attrs + "/>\n";
}

std::string svg_header(double w, double h, const std::string& title) {
  std::string s = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  s += "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" + num(w, 0) + "\" height=\"" + num(h, 0) +
       "\" viewBox=\"0 0 " + num(w, 0) + " " + num(h, 0) + "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  s += "<title>" + xml_escape(title) + "</title>\n";
  s += "<desc>Rendered by herd render (docs/render.md)</desc>\n";
  s += "<rect x=\"0\" y=\"0\" width=\"" + num(w, 0) + "\" height=\"" + num(h, 0) + "\" " +
       fill(render_colors::kBackground) + "/>\n";
  return s;
}

}  // namespace herd::render::detail
