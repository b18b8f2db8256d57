#pragma once
// Number formatting of the study report. Two styles: the paper's results section (the default:
// 3 decimals, "p < 0.001", integral degrees of freedom without decimals) and APA 7 (2 decimals
// for statistics, p with 3 decimals and no leading zero, "p < .001", no leading zero for values
// that cannot exceed 1: η², ε, Kendall's W, r).
#include <string>

namespace nudge::report {

enum class Style { kPaper, kApa };

/// Fixed 3-decimal rendering ("25.852"); NaN/inf render as "n/a".
std::string fmt3(double value);

/// A statistic or a mean: 3 decimals (paper) or 2 (APA); "n/a" when not finite.
std::string fmt_num(double value, Style style = Style::kPaper);

/// A value in [-1, 1] (η², ε, W, r): as fmt_num, without the leading zero in APA (".74").
std::string fmt_unit(double value, Style style = Style::kPaper);

/// Degrees of freedom: "9" when integral (to 1e-9), else 3 decimals ("17.360"; APA "17.36").
std::string fmt_df(double df, Style style = Style::kPaper);

/// "p = 0.015" or "p < 0.001" (the threshold is applied to the unrounded value); APA "p = .015",
/// "p < .001", "p > .999".
std::string fmt_p(double p, Style style = Style::kPaper);

/// Only the value part of fmt_p: "0.015" or "< 0.001" (for table cells).
std::string fmt_p_value(double p, Style style = Style::kPaper);

/// "F(1, 9) = 25.852, p = 0.001".
std::string fmt_F(double F, double df1, double df2, double p, Style style = Style::kPaper);

/// "χ²(3) = 26.753, p < 0.001".
std::string fmt_chisq(double chisq, double df, double p, Style style = Style::kPaper);

/// HTML-escapes &, <, >, " and '.
std::string html_escape(const std::string& text);

/// Escapes LaTeX's special characters (\ { } $ & # ^ _ % ~) for text mode.
std::string latex_escape(const std::string& text);

/// RFC 4648 base64 (with '=' padding).
std::string base64_encode(const std::string& bytes);

}  // namespace nudge::report
