#include "nudge/report/study_data.hpp"

#include <csv.h>
#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace nudge::report {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct JsonReader {
  std::string file;

  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    throw std::runtime_error(fmt::format("{}: {}: {}", file, where, what));
  }

  const json& member(const json& obj, const std::string& key, const std::string& where) const {
    if (!obj.is_object()) fail(where, "expected an object");
    auto it = obj.find(key);
    if (it == obj.end()) fail(where, fmt::format("missing key \"{}\"", key));
    return *it;
  }

  // null stands for "not computable" (NaN), which JSON cannot represent.
  double number(const json& obj, const std::string& key, const std::string& where) const {
    const json& v = member(obj, key, where);
    if (v.is_null()) return kNaN;
    if (!v.is_number()) fail(where + "." + key, fmt::format("expected a number, got {}", v.type_name()));
    return v.get<double>();
  }

  std::optional<double> opt_number(const json& obj, const std::string& key, const std::string& where) const {
    // null = "not computable" (e.g. GG/HF with fewer subjects than conditions), not NaN.
    if (!obj.is_object() || !obj.contains(key) || obj[key].is_null()) return std::nullopt;
    return number(obj, key, where);
  }

  // Subject ids may be written as strings or integers; the CSVs compare them as text.
  std::vector<std::string> ids(const json& obj, const std::string& key, const std::string& where) const {
    std::vector<std::string> out;
    if (!obj.is_object() || !obj.contains(key)) return out;
    const json& v = obj[key];
    if (!v.is_array()) fail(where + "." + key, "expected an array of subject ids");
    for (const auto& x : v) {
      if (x.is_string()) out.push_back(x.get<std::string>());
      else if (x.is_number_integer()) out.push_back(std::to_string(x.get<long long>()));
      else fail(where + "." + key, "subject ids must be strings or integers");
    }
    return out;
  }

  std::string string(const json& obj, const std::string& key, const std::string& where) const {
    const json& v = member(obj, key, where);
    if (!v.is_string()) fail(where + "." + key, fmt::format("expected a string, got {}", v.type_name()));
    return v.get<std::string>();
  }

  std::map<std::string, Descriptive> descriptives(const json& obj, const std::string& where) const {
    if (!obj.is_object()) fail(where, "expected an object keyed by condition");
    std::map<std::string, Descriptive> out;
    for (const auto& [cond, d] : obj.items()) {
      const std::string w = where + "." + cond;
      Descriptive x;
      x.mean = number(d, "mean", w);
      x.sd = number(d, "sd", w);
      x.ci95_lower = number(d, "ci95_lower", w);
      x.ci95_upper = number(d, "ci95_upper", w);
      const double n = number(d, "n", w);
      if (!std::isfinite(n) || n < 0 || n != std::floor(n)) fail(w + ".n", "expected a non-negative integer");
      x.n = static_cast<int>(n);
      out[cond] = x;
    }
    return out;
  }

  std::vector<PairwiseTest> posthoc(const json& arr, const std::string& where, const char* stat_key,
                                    const char* second_key) const {
    if (!arr.is_array()) fail(where, "expected an array");
    std::vector<PairwiseTest> out;
    for (std::size_t i = 0; i < arr.size(); ++i) {
      const std::string w = fmt::format("{}[{}]", where, i);
      PairwiseTest t;
      t.a = string(arr[i], "a", w);
      t.b = string(arr[i], "b", w);
      t.statistic = opt_number(arr[i], stat_key, w).value_or(kNaN);
      t.df_or_z = opt_number(arr[i], second_key, w).value_or(kNaN);
      t.p = number(arr[i], "p", w);
      t.p_bonf = number(arr[i], "p_bonf", w);
      out.push_back(t);
    }
    return out;
  }
};

}  // namespace

StudyStats load_stats(const fs::path& stats_json) {
  std::ifstream in(stats_json);
  if (!in) throw std::runtime_error(fmt::format("cannot open {}", stats_json.string()));
  json root;
  try {
    root = json::parse(in);
  } catch (const json::parse_error& e) {
    throw std::runtime_error(fmt::format("{}: not valid JSON: {}", stats_json.string(), e.what()));
  }
  const JsonReader r{stats_json.string()};
  StudyStats s;
  if (!root.is_object()) r.fail("(root)", "expected an object");

  if (root.contains("metrics")) {
    const json& metrics = root["metrics"];
    if (!metrics.is_object()) r.fail("metrics", "expected an object");
    for (const auto& [name, m] : metrics.items()) {
      const std::string w = "metrics." + name;
      MetricStats ms;
      ms.descriptives = r.descriptives(r.member(m, "descriptives", w), w + ".descriptives");
      if (m.contains("shapiro")) {
        const json& sh = m["shapiro"];
        if (!sh.is_object()) r.fail(w + ".shapiro", "expected an object");
        for (const auto& [cond, t] : sh.items())
          ms.shapiro[cond] = {r.number(t, "W", w + ".shapiro." + cond), r.number(t, "p", w + ".shapiro." + cond)};
      }
      // "anova" (nudge-stats/2, any design) or "anova_2way" (nudge-stats/1, the paper's 2x2).
      const char* anova_key = m.contains("anova") ? "anova" : "anova_2way";
      if (m.contains(anova_key)) {
        const json& a2 = m[anova_key];
        if (!a2.is_object()) r.fail(w + "." + anova_key, "expected an object");
        for (const auto& [eff, e] : a2.items()) {
          const std::string we = w + "." + anova_key + "." + eff;
          ms.anova_2way[eff] = {r.number(e, "F", we), r.number(e, "df1", we), r.number(e, "df2", we),
                                r.number(e, "p", we), r.opt_number(e, "pes", we).value_or(kNaN)};
        }
      }
      if (m.contains("anova_1way")) {
        const json& a1 = m["anova_1way"];
        const std::string wa = w + ".anova_1way";
        OneWayAnova o;
        o.F = r.number(a1, "F", wa);
        o.df1 = r.number(a1, "df1", wa);
        o.df2 = r.number(a1, "df2", wa);
        o.p = r.number(a1, "p", wa);
        if (a1.contains("mauchly") && a1["mauchly"].is_object() && a1["mauchly"].contains("W") &&
            !a1["mauchly"]["W"].is_null())
          o.mauchly = NormalityTest{r.number(a1["mauchly"], "W", wa + ".mauchly"),
                                    r.number(a1["mauchly"], "p", wa + ".mauchly")};
        if (a1.contains("gg") && !a1["gg"].is_null()) {
          o.gg_epsilon = r.opt_number(a1["gg"], "epsilon", wa + ".gg");
          o.gg_df1 = r.opt_number(a1["gg"], "df1", wa + ".gg");
          o.gg_df2 = r.opt_number(a1["gg"], "df2", wa + ".gg");
          o.gg_p = r.opt_number(a1["gg"], "p", wa + ".gg");
        }
        if (a1.contains("hf") && !a1["hf"].is_null()) {
          o.hf_epsilon = r.opt_number(a1["hf"], "epsilon", wa + ".hf");
          o.hf_p = r.opt_number(a1["hf"], "p", wa + ".hf");
        }
        // "reported" is what the sentence quotes; without it, fall back to the uncorrected test.
        o.reported_F = o.F, o.reported_df1 = o.df1, o.reported_df2 = o.df2, o.reported_p = o.p;
        if (a1.contains("reported")) {
          const json& rep = a1["reported"];
          const std::string wr = wa + ".reported";
          o.reported_correction = r.string(rep, "correction", wr);
          if (o.reported_correction != "GG" && o.reported_correction != "none" && o.reported_correction != "HF")
            r.fail(wr + ".correction", fmt::format("unknown correction \"{}\" (expected GG or none)",
                                                    o.reported_correction));
          o.reported_F = r.number(rep, "F", wr);
          o.reported_df1 = r.number(rep, "df1", wr);
          o.reported_df2 = r.number(rep, "df2", wr);
          o.reported_p = r.number(rep, "p", wr);
        }
        ms.anova_1way = o;
      }
      if (m.contains("posthoc")) ms.posthoc = r.posthoc(m["posthoc"], w + ".posthoc", "t", "df");
      s.metrics[name] = std::move(ms);
    }
  }

  if (root.contains("likert") && !root["likert"].is_null()) {
    const json& l = root["likert"];
    LikertStats ls;
    ls.descriptives = r.descriptives(r.member(l, "descriptives", "likert"), "likert.descriptives");
    if (l.contains("friedman") && !l["friedman"].is_null()) {
      const json& f = l["friedman"];
      ls.friedman = FriedmanTest{r.number(f, "chisq", "likert.friedman"), r.number(f, "df", "likert.friedman"),
                                 r.number(f, "p", "likert.friedman"),
                                 r.opt_number(f, "kendall_W", "likert.friedman")};
    }
    if (l.contains("posthoc")) ls.posthoc = r.posthoc(l["posthoc"], "likert.posthoc", "V", "z");
    s.likert_subjects = r.ids(l, "subjects", "likert");
    s.likert = std::move(ls);
  }

  if (root.contains("preferences")) {
    const json& p = root["preferences"];
    if (!p.is_object()) r.fail("preferences", "expected an object of counts by condition");
    for (const auto& [cond, c] : p.items()) {
      if (!c.is_number_integer() || c.get<long>() < 0)
        r.fail("preferences." + cond, "expected a non-negative integer count");
      s.preferences[cond] = c.get<int>();
    }
  }
  if (root.contains("n_subjects")) {
    const json& n = root["n_subjects"];
    if (!n.is_number_integer()) r.fail("n_subjects", "expected an integer");
    s.n_subjects = n.get<int>();
  }
  s.subjects = r.ids(root, "subjects", "(root)");
  s.excluded_subjects = r.ids(root, "excluded_subjects", "(root)");
  if (root.contains("units") && root["units"].is_object())
    for (const auto& [k, v] : root["units"].items())
      if (v.is_string()) s.units[k] = v.get<std::string>();
  if (root.contains("warnings")) {
    const json& w = root["warnings"];
    if (!w.is_array()) r.fail("warnings", "expected an array");
    for (const auto& x : w) s.warnings.push_back(x.is_string() ? x.get<std::string>() : x.dump());
  }
  return s;
}

namespace {

struct CsvCollector {
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> current;
};

void on_field(void* data, std::size_t len, void* user) {
  auto* c = static_cast<CsvCollector*>(user);
  c->current.emplace_back(data ? static_cast<const char*>(data) : "", data ? len : 0);
}

void on_record(int, void* user) {
  auto* c = static_cast<CsvCollector*>(user);
  c->rows.push_back(std::move(c->current));
  c->current.clear();
}

struct Table {
  std::string file;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;

  std::size_t column(const std::string& name) const {
    auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end())
      throw std::runtime_error(fmt::format("{}: missing column \"{}\"", file, name));
    return static_cast<std::size_t>(it - header.begin());
  }
};

Table read_table(const fs::path& file) {
  auto rows = read_csv(file);
  if (rows.empty()) throw std::runtime_error(fmt::format("{}: empty file (no header)", file.string()));
  Table t{file.string(), rows.front(), {}};
  if (!t.header.empty() && t.header[0].rfind("\xEF\xBB\xBF", 0) == 0) t.header[0].erase(0, 3);  // UTF-8 BOM
  t.rows.assign(std::make_move_iterator(rows.begin() + 1), std::make_move_iterator(rows.end()));
  return t;
}

bool parse_finite(const std::string& text, double& value) {
  if (text.empty()) return false;
  std::size_t used = 0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    return false;
  }
  return used == text.size() && std::isfinite(value);
}

}  // namespace

std::vector<std::vector<std::string>> read_csv(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error(fmt::format("cannot open {}", file.string()));
  std::stringstream buf;
  buf << in.rdbuf();
  const std::string text = buf.str();

  csv_parser parser;
  if (csv_init(&parser, CSV_STRICT | CSV_STRICT_FINI) != 0)
    throw std::runtime_error("libcsv: csv_init failed");
  CsvCollector collector;
  const std::size_t used = csv_parse(&parser, text.data(), text.size(), on_field, on_record, &collector);
  if (used != text.size() || csv_fini(&parser, on_field, on_record, &collector) != 0) {
    const std::string why = csv_strerror(csv_error(&parser));
    csv_free(&parser);
    throw std::runtime_error(fmt::format("{}: malformed CSV near byte {}: {}", file.string(), used, why));
  }
  csv_free(&parser);
  return std::move(collector.rows);
}

std::vector<SubjectPoint> load_trial_subject_means(const fs::path& trials_csv, const std::string& metric,
                                                   int* skipped) {
  const Table t = read_table(trials_csv);
  const std::size_t cs = t.column("subject"), cc = t.column("condition"), cv = t.column(metric);
  // Keyed by (condition, subject) so that output order is stable.
  std::map<std::pair<std::string, std::string>, std::pair<double, int>> acc;
  int bad = 0;
  for (const auto& row : t.rows) {
    double v = 0;
    if (row.size() <= std::max({cs, cc, cv}) || !parse_finite(row[cv], v)) {
      ++bad;
      continue;
    }
    auto& a = acc[{row[cc], row[cs]}];
    a.first += v;
    a.second += 1;
  }
  if (skipped) *skipped = bad;
  std::vector<SubjectPoint> out;
  for (const auto& [key, sum] : acc) out.push_back({key.second, key.first, sum.first / sum.second});
  return out;
}

std::vector<SubjectPoint> load_likert(const fs::path& likert_csv, int* skipped) {
  const Table t = read_table(likert_csv);
  const std::size_t cs = t.column("subject"), cc = t.column("condition"), cv = t.column("likert");
  std::vector<SubjectPoint> out;
  int bad = 0;
  for (const auto& row : t.rows) {
    double v = 0;
    if (row.size() <= std::max({cs, cc, cv}) || !parse_finite(row[cv], v) || v < 1 || v > 9) {
      ++bad;
      continue;
    }
    out.push_back({row[cs], row[cc], v});
  }
  if (skipped) *skipped = bad;
  return out;
}

std::map<std::string, int> load_preference_counts(const fs::path& preferences_csv) {
  const Table t = read_table(preferences_csv);
  const std::size_t cp = t.column("preferred");
  std::map<std::string, int> counts;
  for (const auto& row : t.rows)
    if (row.size() > cp && !row[cp].empty()) ++counts[row[cp]];
  return counts;
}

}  // namespace nudge::report
