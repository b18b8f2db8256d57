// The report of other designs and its exports, from the statistics module's output on the
// R-checked datasets of tests/fixtures/stats (make_fixtures.R): panels per measure, the
// design's conditions and colours, the non-parametric counterpart when normality fails, the
// tables as CSV (unrounded, = stats.json) and LaTeX (booktabs), APA style, PNG/PDF figures.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include <unistd.h>

#include "nudge/report/report.hpp"
#include "nudge/stats/study.hpp"

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

namespace {

const fs::path kStats = fs::path(NUDGE_SOURCE_DIR) / "tests/fixtures/stats";

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream b;
  b << in.rdbuf();
  return b.str();
}

// The page as text: no &nbsp; and no entity for the apostrophe.
std::string page_text(const fs::path& html) {
  std::string s = std::regex_replace(slurp(html), std::regex("&nbsp;"), " ");
  return std::regex_replace(s, std::regex("&#39;"), "'");
}

// A study folder with a dataset's CSVs and design, and stats.json from the statistics module.
class DesignReport : public ::testing::Test {
 protected:
  fs::path folder(const std::string& dataset) {
    dir_ = fs::temp_directory_path() /
           fmt_name(dataset, ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    for (const char* f : {"trials.csv", "likert.csv", "preferences.csv", "design.yaml"})
      if (fs::exists(kStats / dataset / f)) fs::copy_file(kStats / dataset / f, dir_ / f);
    namespace st = nudge::stats;
    std::optional<st::Design> design;
    if (fs::exists(dir_ / "design.yaml")) design = st::load_design(dir_ / "design.yaml");
    const st::Trials t = st::read_trials(dir_ / "trials.csv", design);
    std::optional<st::Preferences> p;
    if (fs::exists(dir_ / "preferences.csv")) p = st::read_preferences(dir_ / "preferences.csv", t.design);
    stats_ = st::to_json(st::analyze(t, st::read_likert(dir_ / "likert.csv", t.design), p));
    std::ofstream(dir_ / "stats.json") << stats_.dump(2);
    return dir_;
  }
  static std::string fmt_name(const std::string& a, const std::string& b) {
    return "nudge_report_design_" + a + "_" + b + "_" + std::to_string(::getpid());
  }
  void TearDown() override {
    if (!HasFailure() && !dir_.empty()) fs::remove_all(dir_);
  }
  fs::path dir_;
  nlohmann::json stats_;
};

TEST_F(DesignReport, ThreeByTwoHasAPanelPerMeasureAndTheDesignsConditions) {
  const fs::path d = folder("three_by_two");
  nudge::report::ReportOptions o;
  o.render_svg = false;
  const auto r = nudge::report::write_report(d, o);
  EXPECT_TRUE(r.warnings.empty()) << r.warnings.front();
  const std::string html = page_text(r.html);
  for (const char* id : {"fig4a", "fig4b", "fig4c", "fig4d", "fig4e"}) EXPECT_THAT(html, HasSubstr(std::string("id=\"") + id));
  EXPECT_THAT(html, HasSubstr("(a) Completion time"));
  EXPECT_THAT(html, HasSubstr("(e) Effort"));
  EXPECT_THAT(html, HasSubstr("<h2>Figure 1</h2>"));
  EXPECT_THAT(html, HasSubstr("of the six conditions"));
  EXPECT_THAT(html, HasSubstr("auto+VV auto, velocity-velocity"));
  EXPECT_THAT(html, Not(HasSubstr("shared-control condition (S+PV or S+VV)")));
  // The factorial ANOVA in the design's words, with its GG-corrected 2-df effects if needed.
  EXPECT_THAT(html, HasSubstr("The two-way ANOVA revealed a statistically significant change in the completion time"));
  EXPECT_THAT(html, HasSubstr("level of autonomy"));
  EXPECT_THAT(html, HasSubstr("Autonomy (manual vs. shared vs. auto)"));
  EXPECT_THAT(html, HasSubstr("Post hoc paired t tests of the autonomy levels"));
  // An ordinal trial measure and the ratings: rank-based tests, median and IQR.
  EXPECT_THAT(html, HasSubstr("Descriptive statistics [1-7]"));
  EXPECT_THAT(html, HasSubstr("<th>IQR</th>"));
  EXPECT_THAT(html, HasSubstr("The aligned rank transform ANOVA revealed"));
  // The spec: six conditions in the design's order and colours.
  const auto a = html.find("id=\"nudge-figures\">");
  const auto figs = nlohmann::json::parse(html.substr(a + 19, html.find("</script>", a) - a - 19));
  ASSERT_EQ(figs.size(), 5u);
  const auto& domain = figs[0]["spec"]["layer"][0]["encoding"]["color"]["scale"];
  EXPECT_EQ(domain["domain"].size(), 6u);
  EXPECT_EQ(domain["domain"][5], "auto+VV");
  EXPECT_EQ(domain["range"][5], "#222222");
  EXPECT_EQ(figs[3]["spec"]["layer"][0]["encoding"]["y"]["scale"]["domain"], nlohmann::json::array({1, 7}));
}

// Every table as CSV holds stats.json's unrounded numbers; LaTeX uses booktabs.
TEST_F(DesignReport, TablesAsCsvAndLatex) {
  const fs::path d = folder("three_by_three");
  nudge::report::ReportOptions o;
  o.render_svg = false;
  const auto r = nudge::report::write_report(d, o);
  ASSERT_TRUE(fs::is_regular_file(d / "report/tables.tex"));
  const std::string anova = slurp(d / "report/tables/time_anova.csv");
  EXPECT_EQ(anova.substr(0, anova.find('\n')), "effect,F,df1,df2,p,pes,ges");
  // The B:C row carries the F of stats.json to 10 significant digits.
  const double F = stats_["metrics"]["time"]["anova"]["B:C"]["F"].get<double>();
  char want[64];
  std::snprintf(want, sizeof want, "B \u00d7 C,%.10g,4,36,", F);
  EXPECT_THAT(anova, HasSubstr(want));
  const std::string posthoc = slurp(d / "report/tables/time_posthoc.csv");
  EXPECT_THAT(posthoc, HasSubstr("pair,mean_diff,ci95_lower,ci95_upper,t,df,p,p_bonf,d_z,d_z_ci95_lower,d_z_ci95_upper"));
  EXPECT_EQ(std::count(posthoc.begin(), posthoc.end(), '\n'), 1 + 36) << "36 pairs of 9 conditions";
  const std::string tex = slurp(d / "report/tables/time_anova.tex");
  for (const char* s : {"\\begin{table}", "\\toprule", "\\midrule", "\\bottomrule", "$\\eta^2_p$", "\\label{tab:time_anova}",
                        "B $\\times$ C", "\\quad Greenhouse-Geisser ($\\varepsilon$ = "})
    EXPECT_THAT(tex, HasSubstr(s));
  EXPECT_THAT(slurp(d / "report/tables.tex"), HasSubstr("\\label{tab:likert_friedman}"));
  EXPECT_THAT(page_text(r.html), HasSubstr("href=\"tables.tex\""));
  // Listwise deletion and NA are on the page, from stats.json.
  EXPECT_THAT(page_text(r.html), HasSubstr("no value (NA) of length in B1+C2"));
  o.export_tables = false;
  fs::remove_all(d / "report");
  nudge::report::write_report(d, o);
  EXPECT_FALSE(fs::exists(d / "report/tables"));
}

// The paper-like dataset fails Shapiro-Wilk in time: the page says so and shows the
// non-parametric tables; APA style throughout.
TEST_F(DesignReport, NormalityFailureAndApaStyle) {
  const fs::path d = folder("paper_like");
  ASSERT_TRUE(stats_["metrics"]["time"]["normality_rejected"].get<bool>());
  nudge::report::ReportOptions o;
  o.render_svg = false;
  o.style = nudge::report::Style::kApa;
  const auto r = nudge::report::write_report(d, o);
  const std::string html = page_text(r.html);
  EXPECT_THAT(html, HasSubstr("Because normality was rejected, the non-parametric counterparts are reported as well."));
  EXPECT_THAT(html, HasSubstr("Non-parametric: Aligned rank transform ANOVA"));
  EXPECT_THAT(html, HasSubstr("Non-parametric: Friedman test"));
  // APA: F with 2 decimals, p without the leading zero, partial eta squared in the sentence.
  const auto& inv = stats_["metrics"]["time"]["anova"]["involvement"];
  char want[128];
  std::snprintf(want, sizeof want, "F(1, 9) = %.2f, p ", inv["F"].get<double>());
  EXPECT_THAT(html, HasSubstr(want));
  EXPECT_THAT(html, HasSubstr("\u03b7\u00b2p = ."));
  EXPECT_THAT(html, HasSubstr("Numbers in APA style"));
  EXPECT_FALSE(std::regex_search(html, std::regex("p = 0\\.\\d")));
  EXPECT_THAT(html, HasSubstr("Fig. 4."));
}

// PNG and PDF from the SVGs with rsvg-convert (skipped when node or rsvg-convert is absent).
TEST_F(DesignReport, PngAndPdfFigures) {
  const fs::path d = folder("one_factor5");
  nudge::report::ReportOptions o;
  o.png = o.pdf = true;
  const auto r = nudge::report::write_report(d, o);
  if (!r.svg_rendered) GTEST_SKIP() << "SVGs not rendered: " << (r.warnings.empty() ? "" : r.warnings.back());
  if (r.pngs.empty()) GTEST_SKIP() << (r.warnings.empty() ? "no PNG" : r.warnings.back());
  ASSERT_EQ(r.pngs.size(), 4u);
  ASSERT_EQ(r.pdfs.size(), 4u);
  EXPECT_EQ(slurp(r.pngs[0]).substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(slurp(r.pdfs[0]).substr(0, 5), "%PDF-");
  EXPECT_EQ(r.pngs[0].filename(), "fig4a_time.png");
  EXPECT_THAT(page_text(r.html), HasSubstr("href=\"fig4a_time.pdf\""));
  // A missing rsvg-convert is a warning; the SVGs are still there.
  fs::remove_all(d / "report");
  o.rsvg_convert = "/nonexistent/rsvg-convert";
  const auto w = nudge::report::write_report(d, o);
  EXPECT_TRUE(w.pngs.empty());
  EXPECT_EQ(w.svgs.size(), 4u);
  ASSERT_FALSE(w.warnings.empty());
  EXPECT_THAT(w.warnings.front(), HasSubstr("rsvg-convert not found at /nonexistent/rsvg-convert"));
}

}  // namespace

// The public rendering API (used for figures other than the report's, e.g. sweeps).
TEST(RenderFigures, RendersAnyVegaLiteSpec) {
  const fs::path dir = fs::temp_directory_path() / ("nudge_render_figures_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const std::string spec = R"({"data": {"values": [{"x": 1, "y": 2}, {"x": 2, "y": 3}]}, "mark": "line",
      "encoding": {"x": {"field": "x", "type": "quantitative"}, "y": {"field": "y", "type": "quantitative",
      "title": "sweep value"}}})";
  nudge::report::RenderResult r;
  try {
    r = nudge::report::render_figures({{"sweep.svg", spec}}, dir);
  } catch (const std::runtime_error& e) {
    GTEST_SKIP() << e.what();
  }
  if (r.svgs.empty()) GTEST_SKIP() << (r.warnings.empty() ? "" : r.warnings.front());
  EXPECT_EQ(r.svgs.front(), dir / "sweep.svg");
  EXPECT_THAT(slurp(dir / "sweep.svg"), HasSubstr("sweep value"));
  EXPECT_THROW(nudge::report::render_figures({{"bad.svg", "{not json"}}, dir), std::invalid_argument);
  fs::remove_all(dir);
}
