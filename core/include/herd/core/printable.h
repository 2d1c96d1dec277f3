// The one way text reaches stderr: every warning, error and note of herd goes through print_line, which shows the
// input's control characters and bytes that are not UTF-8 as escapes, so no key name, path or value can drive the
// terminal (docs/reliability.md, "Hostile input").
#pragma once

#include <sstream>
#include <string>

namespace herd {

//! `s` safe to print on a terminal, on one line: control characters (C0 including tab and newline, DEL, C1: the
//! escape sequences' introducers) become `\u001b`-style escapes, bytes that are not part of well-formed UTF-8
//! become `\xff`-style escapes, everything else (printable UTF-8) is kept.
std::string printable(const std::string& s);

//! Writes printable(line) and a newline to stderr in one write ("herd: warning: ..." and the like).
void print_line(const std::string& line);

//! A line built with << and given to print_line when the statement ends: `StderrLine() << "herd: note: " << x;`
//! (a trailing newline is dropped; print_line adds one).
class StderrLine {
 public:
  StderrLine() = default;
  StderrLine(const StderrLine&) = delete;
  StderrLine& operator=(const StderrLine&) = delete;
  ~StderrLine() {
    std::string s = text_.str();
    if (!s.empty() && s.back() == '\n') s.pop_back();
    print_line(s);
  }
  template <typename T>
  StderrLine& operator<<(const T& v) {
    text_ << v;
    return *this;
  }

 private:
  std::ostringstream text_;
};

}  // namespace herd
