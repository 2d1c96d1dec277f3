// herd::render::detail: HTML built by one templating path, escaped by construction. Text reaches a page only
// through Html::text (escaped for element content and quoted attributes) or as typed numbers; markup only from
// string literals (templates) or from other Html values. The page's own script and style are hashed for its
// Content-Security-Policy.
#pragma once

#include <initializer_list>
#include <string>
#include <utility>

namespace herd::render::detail {

class Html {
 public:
  Html() = default;
  //! A template: markup written in the source (a string literal), with "{}" where the arguments go.
  template <std::size_t N>
  static Html literal(const char (&markup)[N]) { return Html(std::string(markup, N - 1)); }
  //! Text of the input: every '&', '<', '>', '"' and '\'' escaped, control characters blanked.
  static Html text(const std::string& s);
  static Html number(long long v) { return Html(std::to_string(v)); }
  //! Markup made by herd's own writers from escaped parts (the SVG charts) or compiled in (script, style).
  static Html trusted(std::string markup) { return Html(std::move(markup)); }

  //! The template's "{}" replaced by `args` in order (a missing argument is an empty string).
  Html fill(std::initializer_list<Html> args) const;

  Html& operator+=(const Html& o) {
    s_ += o.s_;
    return *this;
  }
  friend Html operator+(Html a, const Html& b) { return a += b; }
  const std::string& str() const { return s_; }

 private:
  explicit Html(std::string s) : s_(std::move(s)) {}
  std::string s_;
};

//! JSON text for a <script type="application/json"> element: '<', '>' and '&' written as \u003c, \u003e, \u0026
//! (they only occur inside JSON strings), so no "</script" or "<!--" of the input reaches the HTML parser.
Html script_json_text(const std::string& json_text);

//! The CSP source of an inline script or style: "'sha256-BASE64'" of its exact bytes.
std::string csp_hash(const std::string& content);

}  // namespace herd::render::detail
