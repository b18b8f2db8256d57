#pragma once
// Number formatting of the study report, in the style of the paper's results section:
// 3 decimals, "p < 0.001" below that, integral degrees of freedom without decimals.
#include <string>

namespace nudge::report {

/// Fixed 3-decimal rendering ("25.852"); NaN/inf render as "n/a".
std::string fmt3(double value);

/// Degrees of freedom: "9" when integral (to 1e-9), else 3 decimals ("17.360").
std::string fmt_df(double df);

/// "p = 0.015" or "p < 0.001" (the threshold is applied to the unrounded value).
std::string fmt_p(double p);

/// Only the value part of fmt_p: "0.015" or "< 0.001" (for table cells).
std::string fmt_p_value(double p);

/// "F(1, 9) = 25.852, p = 0.001".
std::string fmt_F(double F, double df1, double df2, double p);

/// "χ²(3) = 26.753, p < 0.001".
std::string fmt_chisq(double chisq, double df, double p);

/// HTML-escapes &, <, >, " and '.
std::string html_escape(const std::string& text);

/// RFC 4648 base64 (with '=' padding).
std::string base64_encode(const std::string& bytes);

}  // namespace nudge::report
