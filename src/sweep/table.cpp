#include "nudge/sweep/table.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>

namespace nudge::sweep {
namespace {

using nlohmann::json;

constexpr std::array<const char*, 4> kConds = {"S+PV", "S+VV", "T+PV", "T+VV"};
constexpr std::array<const char*, 4> kCondCols = {"S_PV", "S_VV", "T_PV", "T_VV"};
constexpr std::array<const char*, 3> kMetrics = {"time", "length", "angle"};
constexpr std::array<const char*, 3> kEffects = {"involvement", "coupling", "interaction"};
constexpr std::array<const char*, 3> kStatsEffects = {"involvement", "coupling", "involvement:coupling"};
constexpr std::array<const char*, 5> kTrialExtras = {"success", "cue_time", "submovements", "clutches",
                                                     "grasp_attempts"};

std::string num(double v) {
  if (!std::isfinite(v)) return "";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// A number at a JSON path, NaN when absent or null.
double at(const json& j, std::initializer_list<const char*> path) {
  const json* p = &j;
  for (const char* k : path) {
    if (!p->is_object()) return NAN;
    auto it = p->find(k);
    if (it == p->end()) return NAN;
    p = &*it;
  }
  return p->is_number() ? p->get<double>() : NAN;
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

// Per-condition means of the trial-level columns, from the text of a trials.csv.
std::map<std::string, std::array<double, 4>> trial_means(const std::string& csv, int& trials, int& failed) {
  std::map<std::string, std::array<double, 4>> sum;
  std::array<int, 4> n{};
  trials = failed = 0;
  std::istringstream in(csv);
  std::string line;
  if (!std::getline(in, line)) return {};
  const std::vector<std::string> head = split_csv_line(line);
  auto col = [&](const std::string& name) {
    for (std::size_t i = 0; i < head.size(); ++i)
      if (head[i] == name) return static_cast<int>(i);
    throw std::runtime_error("trials.csv has no column " + name);
  };
  const int c_cond = col("condition");
  std::map<std::string, int> cols;
  for (const char* x : kTrialExtras) cols[x] = col(x);
  for (const char* x : kTrialExtras) sum[x] = {0, 0, 0, 0};
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const std::vector<std::string> f = split_csv_line(line);
    int c = -1;
    for (int i = 0; i < 4; ++i)
      if (f.at(c_cond) == kConds[i]) c = i;
    if (c < 0) continue;
    ++n[c];
    ++trials;
    for (const char* x : kTrialExtras) {
      const std::string& t = f.at(cols[x]);
      double v = 0;
      std::from_chars(t.data(), t.data() + t.size(), v);
      sum[x][c] += v;
      if (std::string(x) == "success" && v == 0.0) ++failed;
    }
  }
  for (auto& [k, a] : sum)
    for (int i = 0; i < 4; ++i) a[i] = n[i] > 0 ? a[i] / n[i] : NAN;
  return sum;
}

}  // namespace

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  bool quoted = false, was_quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char ch = line[i];
    if (quoted) {
      if (ch == '"') {
        if (i + 1 < line.size() && line[i + 1] == '"') {
          cur += '"';
          ++i;
        } else {
          quoted = false;
        }
      } else {
        cur += ch;
      }
    } else if (ch == '"' && cur.empty() && !was_quoted) {
      quoted = was_quoted = true;
    } else if (ch == ',') {
      out.push_back(cur);
      cur.clear();
      was_quoted = false;
    } else if (ch == '\r' && i + 1 == line.size()) {
    } else {
      cur += ch;
    }
  }
  if (quoted) throw std::runtime_error("unbalanced quote in a CSV line");
  out.push_back(cur);
  return out;
}

std::vector<std::string> columns(const SweepPlan& plan) {
  std::vector<std::string> c = {"study", "point", "replicate", "seed"};
  for (const std::string& f : plan.factors) c.push_back(f);
  c.push_back("autonomy_dof");
  c.push_back("n_subjects");
  for (const char* m : kMetrics) {
    for (const char* cc : kCondCols) c.push_back(std::string(m) + "_mean_" + cc);
    for (const char* e : kEffects)
      for (const char* x : {"F", "p", "pes", "diff", "dz"}) c.push_back(std::string(m) + "_" + e + "_" + x);
    for (const char* x : {"F", "df1", "df2", "p", "pes"}) c.push_back(std::string(m) + "_conditions_" + x);
  }
  for (const char* cc : kCondCols) c.push_back(std::string("likert_mean_") + cc);
  for (const char* x : {"likert_friedman_chisq", "likert_friedman_p", "likert_kendall_W", "likert_shared_minus_teleop"})
    c.push_back(x);
  for (const char* cc : kCondCols) c.push_back(std::string("pref_") + cc);
  c.push_back("trials");
  c.push_back("trials_failed");
  for (const char* x : kTrialExtras)
    for (const char* cc : kCondCols) c.push_back(std::string(x) + "_" + cc);
  return c;
}

std::string header_line(const SweepPlan& plan) {
  std::string h;
  for (const std::string& c : columns(plan)) h += (h.empty() ? "" : ",") + csv_field(c);
  return h + "\n";
}

std::string row_line(const SweepPlan& plan, long study, const json& st, const std::string& trials_csv) {
  const PointPlan& p = plan.points[plan.point_of(study)];
  std::vector<std::string> v;
  v.push_back(std::to_string(study));
  v.push_back(std::to_string(p.index));
  v.push_back(std::to_string(plan.replicate_of(study)));
  v.push_back(std::to_string(plan.seed_of(study)));
  for (const std::string& l : p.labels) v.push_back(csv_field(l));
  v.push_back(plan.kind == StudyKind::kVirtual ? std::to_string(p.autonomy_dof) : "");
  const double n = at(st, {"n_subjects"});
  v.push_back(num(n));
  for (const char* m : kMetrics) {
    std::array<double, 4> mean{};
    for (int i = 0; i < 4; ++i) {
      mean[i] = at(st, {"metrics", m, "descriptives", kConds[i], "mean"});
      v.push_back(num(mean[i]));
    }
    const double diffs[3] = {(mean[0] + mean[1]) / 2 - (mean[2] + mean[3]) / 2,
                             (mean[0] + mean[2]) / 2 - (mean[1] + mean[3]) / 2,
                             (mean[0] - mean[1]) - (mean[2] - mean[3])};
    for (int e = 0; e < 3; ++e) {
      const double F = at(st, {"metrics", m, "anova", kStatsEffects[e], "F"});
      v.push_back(num(F));
      v.push_back(num(at(st, {"metrics", m, "anova", kStatsEffects[e], "p"})));
      v.push_back(num(at(st, {"metrics", m, "anova", kStatsEffects[e], "pes"})));
      v.push_back(num(diffs[e]));
      // One numerator df: F = t² of the paired t test on the per-subject contrast, dz = t/√n.
      const double dz = std::sqrt(F / n) * (diffs[e] < 0 ? -1.0 : 1.0);
      v.push_back(num(dz));
    }
    v.push_back(num(at(st, {"metrics", m, "anova_1way", "reported", "F"})));
    v.push_back(num(at(st, {"metrics", m, "anova_1way", "reported", "df1"})));
    v.push_back(num(at(st, {"metrics", m, "anova_1way", "reported", "df2"})));
    v.push_back(num(at(st, {"metrics", m, "anova_1way", "reported", "p"})));
    v.push_back(num(at(st, {"metrics", m, "anova_1way", "pes"})));
  }
  std::array<double, 4> lm{};
  for (int i = 0; i < 4; ++i) {
    lm[i] = at(st, {"likert", "descriptives", kConds[i], "mean"});
    v.push_back(num(lm[i]));
  }
  v.push_back(num(at(st, {"likert", "friedman", "chisq"})));
  v.push_back(num(at(st, {"likert", "friedman", "p"})));
  v.push_back(num(at(st, {"likert", "friedman", "kendall_W"})));
  v.push_back(num((lm[0] + lm[1]) / 2 - (lm[2] + lm[3]) / 2));
  for (int i = 0; i < 4; ++i) v.push_back(num(at(st, {"preferences", kConds[i]})));
  int trials = 0, failed = 0;
  const auto extras = trials_csv.empty() ? std::map<std::string, std::array<double, 4>>{}
                                         : trial_means(trials_csv, trials, failed);
  v.push_back(trials_csv.empty() ? "" : std::to_string(trials));
  v.push_back(trials_csv.empty() ? "" : std::to_string(failed));
  for (const char* x : kTrialExtras)
    for (int i = 0; i < 4; ++i) v.push_back(extras.empty() ? "" : num(extras.at(x)[i]));
  std::string line;
  for (std::size_t i = 0; i < v.size(); ++i) line += (i ? "," : "") + v[i];
  return line + "\n";
}

const std::vector<PaperEffect>& paper_effects() {
  // Directions: shared control was faster, shorter and turned less (Sect. III-D); S+PV
  // outperformed S+VV in trajectory length and angular motion (Sect. IV); the Friedman test
  // was significant with the shared conditions rated higher (Fig. 4d).
  static const std::vector<PaperEffect> list = {
      {"time.involvement", "completion time: shared control faster", "time_involvement_p", "time_involvement_diff",
       -1, "time_involvement_dz"},
      {"length.involvement", "trajectory length: shared control shorter", "length_involvement_p",
       "length_involvement_diff", -1, "length_involvement_dz"},
      {"length.coupling", "trajectory length: position-velocity shorter", "length_coupling_p", "length_coupling_diff",
       -1, "length_coupling_dz"},
      {"angle.involvement", "angular motion: shared control smaller", "angle_involvement_p", "angle_involvement_diff",
       -1, "angle_involvement_dz"},
      {"angle.coupling", "angular motion: position-velocity smaller", "angle_coupling_p", "angle_coupling_diff", -1,
       "angle_coupling_dz"},
      {"likert.friedman", "ratings: shared control rated higher (Friedman)", "likert_friedman_p",
       "likert_shared_minus_teleop", +1, "likert_kendall_W"},
  };
  return list;
}

}  // namespace nudge::sweep
