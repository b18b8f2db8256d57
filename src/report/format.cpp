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

std::string fmt_df(double df) {
  if (!std::isfinite(df)) return "n/a";
  const double r = std::round(df);
  if (std::abs(df - r) < 1e-9) return fmt::format("{:.0f}", r);
  return fmt3(df);
}

std::string fmt_p_value(double p) {
  if (!std::isfinite(p)) return "n/a";
  if (p < 0.001) return "< 0.001";
  return fmt3(p);
}

std::string fmt_p(double p) {
  const std::string v = fmt_p_value(p);
  if (v == "n/a") return "p = n/a";
  return v.front() == '<' ? "p " + v : "p = " + v;
}

std::string fmt_F(double F, double df1, double df2, double p) {
  return fmt::format("F({}, {}) = {}, {}", fmt_df(df1), fmt_df(df2), fmt3(F), fmt_p(p));
}

std::string fmt_chisq(double chisq, double df, double p) {
  return fmt::format("\u03c7\u00b2({}) = {}, {}", fmt_df(df), fmt3(chisq), fmt_p(p));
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
