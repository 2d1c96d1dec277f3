// Internal: the SVG document builder and its text helpers (number formatting, XML escaping, shortening, ticks).
// Every number written into a picture goes through num() or fixed(), so the same input gives the same bytes.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "herd/render/palette.h"

namespace herd::render::detail {

//! v with at most `prec` decimals, trailing zeros and "-0" removed; "0" for non-finite values.
std::string num(double v, int prec = 1);
//! v with exactly `prec` decimals (printf "%.*f").
std::string fixed(double v, int prec);
//! s with &, <, >, " and ' escaped and control characters (other than \n, \t) replaced by spaces.
std::string xml_escape(const std::string& s);
//! At most n bytes of s (never cutting a UTF-8 sequence), with "..." when shortened.
std::string shorten(const std::string& s, std::size_t n);
//! The last n bytes of s (never cutting a UTF-8 sequence), with "..." in front when shortened.
std::string shorten_front(const std::string& s, std::size_t n);
//! A "nice" step (1, 2 or 5 times a power of ten) near range / target_count.
double nice_step(double range, double target_count);
//! Multiples of step in [lo, hi] (at most 200, none for degenerate input), computed without accumulating error.
std::vector<double> ticks(double lo, double hi, double step, double slack = 1e-9);
//! Decimals needed to print multiples of step.
int decimals_for(double step);
//! "x", "y" or "z".
std::string axis_name(int axis);

//! Stroke attributes: colour, width (2 decimals) and `extra` attributes.
std::string stroke(const RenderColor& c, double width, const std::string& extra = "");
//! Fill attributes: colour and `extra` attributes.
std::string fill(const RenderColor& c, const std::string& extra = "");

//! Appends SVG elements to a string; coordinates in pixels, written with num().
class Svg {
 public:
  void raw(const std::string& s) { out_ += s; }
  void line(double x1, double y1, double x2, double y2, const std::string& attrs);
  void rect(double x, double y, double w, double h, const std::string& attrs);
  void circle(double x, double y, double r, const std::string& attrs);
  void text(double x, double y, const std::string& s, const std::string& attrs = "");
  //! One <path> through the points (nothing for fewer than two).
  void polyline(const std::vector<std::array<double, 2>>& pts, const std::string& attrs);
  const std::string& str() const { return out_; }

 private:
  std::string out_;
};

//! XML declaration, <svg> root of w x h pixels, title, description and the white canvas.
std::string svg_header(double w, double h, const std::string& title);

}  // namespace herd::render::detail
