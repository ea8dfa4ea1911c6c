// line_tokens.h: the words of one line of a text mesh file, and numbers read from them, for
// the prescans (text_prescan.cpp, ply_prescan.cpp). The same words as an istringstream's >>
// (split at the "C" locale's white space), without building a stream for every line: on a
// 1.76-million-face OBJ file, building them was 8.6% of a one-pass command's samples, where the
// whole scan was 30%.
#pragma once

#include <cerrno>
#include <cstdlib>
#include <string>
#include <string_view>

namespace feaprep {

class LineTokens {
 public:
  // line must outlive the tokens; its terminating NUL ends the last word for strtod/strtol.
  explicit LineTokens(const std::string& line) : p_(line.c_str()), end_(line.c_str() + line.size()) {}
  // The next word into *t; false at the end of the line.
  bool next(std::string_view* t) {
    while (p_ < end_ && is_space(*p_)) ++p_;
    if (p_ == end_) return false;
    const char* b = p_;
    while (p_ < end_ && !is_space(*p_)) ++p_;
    *t = std::string_view(b, static_cast<size_t>(p_ - b));
    return true;
  }
  static bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\v' || c == '\f' || c == '\r'; }

 private:
  const char* p_;
  const char* end_;
};

// Words are followed by white space, '/' (OBJ corners) or the line's NUL, none of which a
// number contains: strtod and strtol stop at a word's end, and a word that is all number
// ends exactly where they stop.

// A word that is all decimal (or strtod-readable) number: *x, true.
inline bool parse_real(std::string_view t, double* x) {
  if (t.empty()) return false;
  char* end = nullptr;
  *x = std::strtod(t.data(), &end);
  return end == t.data() + t.size();
}

// A word that is all decimal integer (a sign allowed), within a long: *out, true.
inline bool parse_integer(std::string_view t, long* out) {
  if (t.empty()) return false;
  char* end = nullptr;
  errno = 0;
  *out = std::strtol(t.data(), &end, 10);
  return end == t.data() + t.size() && errno == 0;
}

}  // namespace feaprep
