#include "nudge/report/format.hpp"

#include <fmt/format.h>

#include <cmath>

namespace nudge::report {

std::string fmt3(double value) {
  if (!std::isfinite(value)) return "n/a";
  std::string s = fmt::format("{:.3f}", value);
  if (s == "-0.000") s = "0.000";  // no signed zero in a paper table
  return s;
}

namespace {
std::string drop_leading_zero(std::string s) {
  if (s.rfind("0.", 0) == 0) s.erase(0, 1);
  else if (s.rfind("-0.", 0) == 0) s.erase(1, 1);
  return s;
}
}  // namespace

std::string fmt_num(double value, Style style) {
  if (style == Style::kPaper) return fmt3(value);
  if (!std::isfinite(value)) return "n/a";
  std::string s = fmt::format("{:.2f}", value);
  if (s == "-0.00") s = "0.00";
  return s;
}

std::string fmt_unit(double value, Style style) {
  const std::string s = fmt_num(value, style);
  return style == Style::kApa ? drop_leading_zero(s) : s;
}

std::string fmt_df(double df, Style style) {
  if (!std::isfinite(df)) return "n/a";
  const double r = std::round(df);
  if (std::abs(df - r) < 1e-9) return fmt::format("{:.0f}", r);
  return fmt_num(df, style);
}

std::string fmt_p_value(double p, Style style) {
  if (!std::isfinite(p)) return "n/a";
  if (style == Style::kApa) {
    if (p < 0.001) return "< .001";
    if (p >= 0.9995) return "> .999";
    return drop_leading_zero(fmt::format("{:.3f}", p));
  }
  if (p < 0.001) return "< 0.001";
  return fmt3(p);
}

std::string fmt_p(double p, Style style) {
  const std::string v = fmt_p_value(p, style);
  if (v == "n/a") return "p = n/a";
  return v.front() == '<' || v.front() == '>' ? "p " + v : "p = " + v;
}

std::string fmt_F(double F, double df1, double df2, double p, Style style) {
  return fmt::format("F({}, {}) = {}, {}", fmt_df(df1, style), fmt_df(df2, style), fmt_num(F, style), fmt_p(p, style));
}

std::string fmt_chisq(double chisq, double df, double p, Style style) {
  return fmt::format("\u03c7\u00b2({}) = {}, {}", fmt_df(df, style), fmt_num(chisq, style), fmt_p(p, style));
}

std::string latex_escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '\\': out += "\\textbackslash{}"; break;
      case '{': case '}': case '$': case '&': case '#': case '_': case '%':
        out += '\\';
        out += c;
        break;
      case '^': out += "\\textasciicircum{}"; break;
      case '~': out += "\\textasciitilde{}"; break;
      default: out += c;
    }
  }
  return out;
}

std::string html_escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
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

std::string base64_encode(const std::string& bytes) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) |
                       (static_cast<unsigned char>(bytes[i + 1]) << 8) |
                       static_cast<unsigned char>(bytes[i + 2]);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  const std::size_t rest = bytes.size() - i;
  if (rest == 1) {
    const unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += "==";
  } else if (rest == 2) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) |
                       (static_cast<unsigned char>(bytes[i + 1]) << 8);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += '=';
  }
  return out;
}

}  // namespace nudge::report
