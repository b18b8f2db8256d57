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

// ------------------------------------------------------------------------------- design

std::vector<std::string> DesignInfo::labels() const {
  std::vector<std::string> out;
  for (const auto& c : conditions) out.push_back(c.label);
  return out;
}

std::vector<std::string> DesignInfo::effects() const {
  const int k = static_cast<int>(factors.size());
  std::vector<std::string> out;
  for (int size = 1; size <= k; ++size) {
    std::vector<int> pick(static_cast<std::size_t>(size));
    for (int i = 0; i < size; ++i) pick[static_cast<std::size_t>(i)] = i;
    while (true) {
      std::string name;
      for (int f : pick) name += (name.empty() ? "" : ":") + factors[static_cast<std::size_t>(f)].name;
      out.push_back(name);
      int i = size - 1;
      while (i >= 0 && pick[static_cast<std::size_t>(i)] == k - size + i) --i;
      if (i < 0) break;
      ++pick[static_cast<std::size_t>(i)];
      for (int j = i + 1; j < size; ++j) pick[static_cast<std::size_t>(j)] = pick[static_cast<std::size_t>(j - 1)] + 1;
    }
  }
  return out;
}

const MeasureInfo* DesignInfo::measure(const std::string& name) const {
  for (const auto& m : measures)
    if (m.name == name) return &m;
  return nullptr;
}

const FactorInfo* DesignInfo::factor(const std::string& name) const {
  for (const auto& f : factors)
    if (f.name == name) return &f;
  return nullptr;
}

std::string DesignInfo::colour(const std::string& label) const {
  for (const auto& c : conditions)
    if (c.label == label) return c.colour;
  return "#888888";
}

const DesignInfo& paper_design_info() {
  static const DesignInfo d = [] {
    DesignInfo x;
    x.name = "paper 2x2 (human involvement x motion control type)";
    x.factors = {{"involvement", "human involvement in the control", {{"S", "shared control"}, {"T", "teleoperation"}}},
                 {"coupling", "motion control type", {{"PV", "position-velocity"}, {"VV", "velocity-velocity"}}}};
    x.conditions = {{"S+PV", {"S", "PV"}, "#2166ac"}, {"S+VV", {"S", "VV"}, "#67a9cf"},
                    {"T+PV", {"T", "PV"}, "#b2182b"}, {"T+VV", {"T", "VV"}, "#ef8a62"}};
    auto metric = [](std::string n, std::string l, std::string ph, std::string u) {
      MeasureInfo m{std::move(n), std::move(l), std::move(ph), std::move(u)};
      m.better = "lower";
      m.min = 0.0;
      return m;
    };
    x.measures = {metric("time", "Completion time", "task completion time", "s"),
                  metric("length", "Trajectory length", "trajectory length", "m"),
                  metric("angle", "Angular motion", "angular motion", "rad")};
    MeasureInfo likert{"likert", "Perceived effectiveness", "perceived effectiveness", ""};
    likert.kind = "ordinal";
    likert.better = "higher";
    likert.source = "ratings";
    likert.min = 1;
    likert.max = 9;
    x.measures.push_back(likert);
    return x;
  }();
  return d;
}

// ------------------------------------------------------------------------------- stats.json

namespace {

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
  double nan_or(const json& obj, const std::string& key, const std::string& where) const {
    return opt_number(obj, key, where).value_or(kNaN);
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
  std::string opt_string(const json& obj, const std::string& key, const std::string& where, const std::string& def) const {
    if (!obj.is_object() || !obj.contains(key) || obj[key].is_null()) return def;
    return string(obj, key, where);
  }
  const json& array(const json& obj, const std::string& key, const std::string& where) const {
    const json& v = member(obj, key, where);
    if (!v.is_array()) fail(where + "." + key, "expected an array");
    return v;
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
      x.median = nan_or(d, "median", w);
      x.q1 = nan_or(d, "q1", w);
      x.q3 = nan_or(d, "q3", w);
      out[cond] = x;
    }
    return out;
  }

  // Paired t tests (t, df) or Wilcoxon tests (V, z).
  std::vector<PairwiseTest> posthoc(const json& arr, const std::string& where, const char* stat_key,
                                    const char* second_key) const {
    if (!arr.is_array()) fail(where, "expected an array");
    std::vector<PairwiseTest> out;
    for (std::size_t i = 0; i < arr.size(); ++i) {
      const std::string w = fmt::format("{}[{}]", where, i);
      const json& x = arr[i];
      PairwiseTest t;
      t.a = string(x, "a", w);
      t.b = string(x, "b", w);
      t.statistic = nan_or(x, stat_key, w);
      t.df_or_z = nan_or(x, second_key, w);
      t.p = number(x, "p", w);
      t.p_bonf = number(x, "p_bonf", w);
      t.mean_diff = nan_or(x, "mean_diff", w);
      t.ci95_lower = nan_or(x, "ci95_lower", w);
      t.ci95_upper = nan_or(x, "ci95_upper", w);
      t.d_z = nan_or(x, "d_z", w);
      t.d_z_lower = nan_or(x, "d_z_ci95_lower", w);
      t.d_z_upper = nan_or(x, "d_z_ci95_upper", w);
      t.r = nan_or(x, "r", w);
      if (x.is_object() && x.contains("exact")) {
        if (!x["exact"].is_boolean()) fail(w + ".exact", "expected true or false");
        t.exact = x["exact"].get<bool>();
      }
      out.push_back(t);
    }
    return out;
  }

  AnovaEffect effect(const json& e, const std::string& w) const {
    AnovaEffect o;
    o.F = number(e, "F", w);
    o.df1 = number(e, "df1", w);
    o.df2 = number(e, "df2", w);
    o.p = number(e, "p", w);
    o.pes = nan_or(e, "pes", w);
    o.ges = nan_or(e, "ges", w);
    if (e.contains("mauchly") && e["mauchly"].is_object() && e["mauchly"].contains("W") && !e["mauchly"]["W"].is_null())
      o.mauchly = NormalityTest{number(e["mauchly"], "W", w + ".mauchly"), number(e["mauchly"], "p", w + ".mauchly")};
    if (e.contains("gg") && !e["gg"].is_null()) {
      o.gg_epsilon = opt_number(e["gg"], "epsilon", w + ".gg");
      o.gg_df1 = opt_number(e["gg"], "df1", w + ".gg");
      o.gg_df2 = opt_number(e["gg"], "df2", w + ".gg");
      o.gg_p = opt_number(e["gg"], "p", w + ".gg");
    }
    if (e.contains("hf") && !e["hf"].is_null()) {
      o.hf_epsilon = opt_number(e["hf"], "epsilon", w + ".hf");
      o.hf_df1 = opt_number(e["hf"], "df1", w + ".hf");
      o.hf_df2 = opt_number(e["hf"], "df2", w + ".hf");
      o.hf_p = opt_number(e["hf"], "p", w + ".hf");
    }
    // "reported" is what the sentence quotes; without it, the uncorrected test.
    o.reported_F = o.F, o.reported_df1 = o.df1, o.reported_df2 = o.df2, o.reported_p = o.p;
    if (e.contains("reported")) {
      const json& rep = e["reported"];
      const std::string wr = w + ".reported";
      o.reported_correction = string(rep, "correction", wr);
      if (o.reported_correction != "GG" && o.reported_correction != "none" && o.reported_correction != "HF")
        fail(wr + ".correction", fmt::format("unknown correction \"{}\" (expected GG or none)", o.reported_correction));
      o.reported_F = number(rep, "F", wr);
      o.reported_df1 = number(rep, "df1", wr);
      o.reported_df2 = number(rep, "df2", wr);
      o.reported_p = number(rep, "p", wr);
    }
    return o;
  }

  RankTests ranks(const json& m, const std::string& w) const {
    RankTests r;
    if (m.contains("friedman") && !m["friedman"].is_null()) {
      const json& f = m["friedman"];
      const std::string wf = w + ".friedman";
      r.friedman = FriedmanTest{number(f, "chisq", wf), number(f, "df", wf), number(f, "p", wf),
                                opt_number(f, "kendall_W", wf), static_cast<int>(nan_or(f, "n", wf) >= 0 ? nan_or(f, "n", wf) : 0)};
    }
    if (m.contains("posthoc")) r.posthoc = posthoc(m["posthoc"], w + ".posthoc", "V", "z");
    if (m.contains("art")) {
      const json& a = m["art"];
      if (!a.is_object()) fail(w + ".art", "expected an object keyed by effect");
      for (const auto& [eff, e] : a.items()) {
        const std::string we = w + ".art." + eff;
        r.art[eff] = {number(e, "F", we), number(e, "df1", we), number(e, "df2", we), number(e, "p", we),
                      nan_or(e, "pes", we)};
      }
    }
    return r;
  }

  MetricStats metric(const json& m, const std::string& w, const std::string& kind) const {
    MetricStats ms;
    ms.kind = opt_string(m, "kind", w, kind);
    if (ms.kind != "continuous" && ms.kind != "ordinal") fail(w + ".kind", "expected continuous or ordinal");
    ms.descriptives = descriptives(member(m, "descriptives", w), w + ".descriptives");
    ms.subjects = ids(m, "subjects", w);
    if (m.contains("constant") && m["constant"].is_boolean()) ms.constant = m["constant"].get<bool>();
    if (ms.kind == "ordinal") {
      ms.ranks = ranks(m, w);
      return ms;
    }
    if (m.contains("shapiro")) {
      const json& sh = m["shapiro"];
      if (!sh.is_object()) fail(w + ".shapiro", "expected an object");
      for (const auto& [cond, t] : sh.items())
        ms.shapiro[cond] = {number(t, "W", w + ".shapiro." + cond), number(t, "p", w + ".shapiro." + cond)};
    }
    // "anova" (nudge-stats/2, any design) or "anova_2way" (nudge-stats/1, the paper's 2x2).
    const char* anova_key = m.contains("anova") ? "anova" : "anova_2way";
    if (m.contains(anova_key)) {
      const json& a2 = m[anova_key];
      if (!a2.is_object()) fail(w + "." + anova_key, "expected an object");
      for (const auto& [eff, e] : a2.items()) ms.anova[eff] = effect(e, w + "." + anova_key + "." + eff);
    }
    if (m.contains("anova_1way")) ms.anova_1way = effect(m["anova_1way"], w + ".anova_1way");
    if (m.contains("posthoc")) ms.posthoc = posthoc(m["posthoc"], w + ".posthoc", "t", "df");
    if (m.contains("posthoc_factors")) {
      const json& pf = m["posthoc_factors"];
      if (!pf.is_object()) fail(w + ".posthoc_factors", "expected an object keyed by factor");
      for (const auto& [f, arr] : pf.items()) ms.posthoc_factors[f] = posthoc(arr, w + ".posthoc_factors." + f, "t", "df");
    }
    if (m.contains("nonparametric") && m["nonparametric"].is_object()) ms.ranks = ranks(m["nonparametric"], w + ".nonparametric");
    return ms;
  }

  DesignInfo design(const json& d) const {
    DesignInfo x;
    x.name = opt_string(d, "name", "design", "");
    x.origin = opt_string(d, "origin", "design", "");
    x.separator = opt_string(d, "separator", "design", "+");
    x.conditions_noun = opt_string(d, "conditions_noun", "design", "conditions");
    const json& factors = array(d, "factors", "design");
    for (std::size_t i = 0; i < factors.size(); ++i) {
      const std::string w = fmt::format("design.factors[{}]", i);
      FactorInfo f{string(factors[i], "name", w), opt_string(factors[i], "label", w, ""), {}};
      const json& levels = array(factors[i], "levels", w);
      for (std::size_t j = 0; j < levels.size(); ++j) {
        const std::string wl = fmt::format("{}.levels[{}]", w, j);
        f.levels.push_back({string(levels[j], "name", wl), opt_string(levels[j], "label", wl, "")});
        if (f.levels.back().label.empty()) f.levels.back().label = f.levels.back().name;
      }
      if (f.label.empty()) f.label = f.name;
      x.factors.push_back(std::move(f));
    }
    const json& conds = array(d, "conditions", "design");
    for (std::size_t i = 0; i < conds.size(); ++i) {
      const std::string w = fmt::format("design.conditions[{}]", i);
      ConditionInfo c{string(conds[i], "label", w), {}, opt_string(conds[i], "colour", w, "#888888")};
      if (conds[i].contains("levels") && conds[i]["levels"].is_array())
        for (const auto& l : conds[i]["levels"])
          if (l.is_string()) c.levels.push_back(l.get<std::string>());
      x.conditions.push_back(std::move(c));
    }
    const json& measures = array(d, "measures", "design");
    for (std::size_t i = 0; i < measures.size(); ++i) {
      const std::string w = fmt::format("design.measures[{}]", i);
      const json& m = measures[i];
      MeasureInfo mi;
      mi.name = string(m, "name", w);
      mi.label = opt_string(m, "label", w, mi.name);
      mi.phrase = opt_string(m, "phrase", w, mi.label);
      mi.unit = opt_string(m, "unit", w, "");
      mi.kind = opt_string(m, "kind", w, "continuous");
      mi.better = opt_string(m, "better", w, "none");
      mi.source = opt_string(m, "source", w, "trials");
      mi.min = opt_number(m, "min", w);
      mi.max = opt_number(m, "max", w);
      x.measures.push_back(std::move(mi));
    }
    return x;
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
  s.design = root.contains("design") ? r.design(root["design"]) : paper_design_info();

  if (root.contains("metrics")) {
    const json& metrics = root["metrics"];
    if (!metrics.is_object()) r.fail("metrics", "expected an object");
    for (const auto& [name, m] : metrics.items()) {
      const MeasureInfo* info = s.design.measure(name);
      s.metrics[name] = r.metric(m, "metrics." + name, info ? info->kind : "continuous");
    }
  }
  // nudge-stats/1 kept the ratings apart, under "likert".
  if (!s.metrics.count("likert") && root.contains("likert") && !root["likert"].is_null()) {
    MetricStats ls = r.metric(root["likert"], "likert", "ordinal");
    ls.subjects = r.ids(root["likert"], "subjects", "likert");
    s.metrics["likert"] = std::move(ls);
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

namespace {

// The condition label of each row: the `condition` column, or the design's factor columns
// (level names) mapped to the label of that combination.
struct ConditionOf {
  std::optional<std::size_t> label;
  std::vector<std::size_t> factors;
  std::map<std::vector<std::string>, std::string> by_levels;
  std::size_t max_column = 0;

  ConditionOf(const Table& t, const DesignInfo& d) {
    auto it = std::find(t.header.begin(), t.header.end(), "condition");
    if (it != t.header.end() || d.factors.empty()) {
      label = t.column("condition");
      max_column = *label;
      return;
    }
    for (const auto& f : d.factors) {
      factors.push_back(t.column(f.name));
      max_column = std::max(max_column, factors.back());
    }
    for (const auto& c : d.conditions) by_levels[c.levels] = c.label;
  }
  // Empty when the row names no known combination.
  std::string operator()(const std::vector<std::string>& row) const {
    if (label) return row[*label];
    std::vector<std::string> levels;
    for (std::size_t c : factors) levels.push_back(row[c]);
    auto it = by_levels.find(levels);
    return it == by_levels.end() ? std::string() : it->second;
  }
};

}  // namespace

std::vector<SubjectPoint> load_trial_subject_means(const fs::path& trials_csv, const std::string& metric,
                                                   int* skipped, const DesignInfo& design) {
  const Table t = read_table(trials_csv);
  const std::size_t cs = t.column("subject"), cv = t.column(metric);
  const ConditionOf condition(t, design);
  // Keyed by (condition, subject) so that output order is stable.
  std::map<std::pair<std::string, std::string>, std::pair<double, int>> acc;
  int bad = 0;
  for (const auto& row : t.rows) {
    double v = 0;
    if (row.size() > cv && row[cv] == "NA") continue;  // a missing value: stats.json reports it
    if (row.size() <= std::max({cs, cv, condition.max_column}) || !parse_finite(row[cv], v)) {
      ++bad;
      continue;
    }
    const std::string cond = condition(row);
    if (cond.empty()) {
      ++bad;
      continue;
    }
    auto& a = acc[{cond, row[cs]}];
    a.first += v;
    a.second += 1;
  }
  if (skipped) *skipped = bad;
  std::vector<SubjectPoint> out;
  for (const auto& [key, sum] : acc) out.push_back({key.second, key.first, sum.first / sum.second});
  return out;
}

std::vector<SubjectPoint> load_likert(const fs::path& likert_csv, int* skipped, const std::string& item, double min,
                                      double max, const DesignInfo& design) {
  const Table t = read_table(likert_csv);
  const std::size_t cs = t.column("subject"), cv = t.column(item);
  const ConditionOf condition(t, design);
  std::vector<SubjectPoint> out;
  int bad = 0;
  for (const auto& row : t.rows) {
    double v = 0;
    if (row.size() > cv && row[cv] == "NA") continue;
    if (row.size() <= std::max({cs, cv, condition.max_column}) || !parse_finite(row[cv], v) || v < min || v > max ||
        condition(row).empty()) {
      ++bad;
      continue;
    }
    out.push_back({row[cs], condition(row), v});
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
