// Study designs: the paper's, one read from a YAML file, or one inferred from the data.
#include "nudge/stats/design.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include "nudge/config/reader.hpp"
#include "nudge/util/utf8.hpp"

namespace nudge::stats {

std::optional<int> Design::cell_index(std::string_view label) const {
  for (int i = 0; i < num_cells(); ++i)
    if (cells[static_cast<size_t>(i)].label == label) return i;
  return std::nullopt;
}

std::vector<std::string> Design::cell_labels() const {
  std::vector<std::string> out;
  for (const auto& c : cells) out.push_back(c.label);
  return out;
}

int Design::cell_of(const std::vector<int>& levels) const {
  int index = 0;
  for (size_t f = 0; f < factors.size(); ++f)
    index = index * static_cast<int>(factors[f].levels.size()) + levels[f];
  return index;
}

std::vector<const Measure*> Design::all_measures() const {
  std::vector<const Measure*> out;
  for (const auto& m : measures) out.push_back(&m);
  for (const auto& m : ratings) out.push_back(&m);
  return out;
}

std::vector<Effect> effects(const Design& d) {
  const int k = static_cast<int>(d.factors.size());
  std::vector<Effect> out;
  for (int size = 1; size <= k; ++size) {
    // Subsets of `size` factors in lexicographic order (as R expands A*B*C).
    std::vector<int> pick(static_cast<size_t>(size));
    for (int i = 0; i < size; ++i) pick[static_cast<size_t>(i)] = i;
    while (true) {
      Effect e;
      e.factors = pick;
      for (int f : pick) e.name += (e.name.empty() ? "" : ":") + d.factors[static_cast<size_t>(f)].name;
      out.push_back(std::move(e));
      int i = size - 1;
      while (i >= 0 && pick[static_cast<size_t>(i)] == k - size + i) --i;
      if (i < 0) break;
      ++pick[static_cast<size_t>(i)];
      for (int j = i + 1; j < size; ++j) pick[static_cast<size_t>(j)] = pick[static_cast<size_t>(j - 1)] + 1;
    }
  }
  return out;
}

namespace {

// Default colours. Two factors whose second has two levels: a dark/light pair per level of the
// first (the paper's scheme: blue pair, red pair, ...); otherwise Tableau 10.
const char* const kPairs[][2] = {{"#2166ac", "#67a9cf"}, {"#b2182b", "#ef8a62"}, {"#1b7837", "#7fbf7b"},
                                 {"#762a83", "#af8dc3"}, {"#b35806", "#f1a340"}, {"#01665e", "#5ab4ac"}};
const char* const kTableau10[] = {"#4e79a7", "#f28e2b", "#e15759", "#76b7b2", "#59a14f",
                                  "#edc948", "#b07aa1", "#ff9da7", "#9c755f", "#bab0ac"};

std::string default_colour(const Design& d, const Cell& c, size_t index) {
  if (d.factors.size() == 2 && d.factors[1].levels.size() == 2 && d.factors[0].levels.size() <= 6)
    return kPairs[c.levels[0]][c.levels[1]];
  return kTableau10[index % 10];
}

// Every combination of levels, last factor fastest; labels joined by the separator.
void make_cells(Design& d) {
  d.cells.clear();
  size_t total = 1;
  for (const auto& f : d.factors) total *= f.levels.size();
  for (size_t i = 0; i < total; ++i) {
    Cell c;
    c.levels.assign(d.factors.size(), 0);
    size_t rest = i;
    for (size_t f = d.factors.size(); f-- > 0;) {
      c.levels[f] = static_cast<int>(rest % d.factors[f].levels.size());
      rest /= d.factors[f].levels.size();
    }
    for (size_t f = 0; f < d.factors.size(); ++f)
      c.label += (f ? d.separator : "") + d.factors[f].levels[static_cast<size_t>(c.levels[f])].name;
    d.cells.push_back(std::move(c));
  }
  for (size_t i = 0; i < d.cells.size(); ++i) d.cells[i].colour = default_colour(d, d.cells[i], i);
}

Measure paper_measure(std::string name, std::string label, std::string phrase, std::string unit) {
  Measure m;
  m.name = std::move(name);
  m.label = std::move(label);
  m.phrase = std::move(phrase);
  m.unit = std::move(unit);
  m.better = Better::kLower;
  m.min = 0.0;
  return m;
}

Measure paper_rating() {
  Measure m;
  m.name = "likert";
  m.label = "Perceived effectiveness";
  m.phrase = "perceived effectiveness";
  m.kind = MeasureKind::kOrdinal;
  m.better = Better::kHigher;
  m.min = 1;
  m.max = 9;
  m.integer = true;
  return m;
}

void default_measures(Design& d) {
  d.measures = {paper_measure("time", "Completion time", "task completion time", "s"),
                paper_measure("length", "Trajectory length", "trajectory length", "m"),
                paper_measure("angle", "Angular motion", "angular motion", "rad")};
  d.ratings = {paper_rating()};
}

Design make_paper_design() {
  Design d;
  d.name = "paper 2x2 (human involvement x motion control type)";
  d.origin = "paper";
  d.conditions_noun = "feedback conditions";
  d.factors = {{"involvement", "human involvement in the control", {{"S", "shared control"}, {"T", "teleoperation"}}},
               {"coupling", "motion control type", {{"PV", "position-velocity"}, {"VV", "velocity-velocity"}}}};
  make_cells(d);  // S+PV, S+VV, T+PV, T+VV in the paper's blue and red pairs
  default_measures(d);
  return d;
}

// Natural order: runs of digits compare as numbers ("L2" < "L10"), the rest as text.
bool natural_less(const std::string& a, const std::string& b) {
  size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (std::isdigit(static_cast<unsigned char>(a[i])) && std::isdigit(static_cast<unsigned char>(b[j]))) {
      size_t ie = i, je = j;
      while (ie < a.size() && std::isdigit(static_cast<unsigned char>(a[ie]))) ++ie;
      while (je < b.size() && std::isdigit(static_cast<unsigned char>(b[je]))) ++je;
      std::string na = a.substr(i, ie - i), nb = b.substr(j, je - j);
      na.erase(0, std::min(na.find_first_not_of('0'), na.size()));
      nb.erase(0, std::min(nb.find_first_not_of('0'), nb.size()));
      if (na.size() != nb.size()) return na.size() < nb.size();
      if (na != nb) return na < nb;
      i = ie;
      j = je;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i;
      ++j;
    }
  }
  if ((a.size() - i) != (b.size() - j)) return a.size() - i < b.size() - j;
  return a < b;
}

std::vector<std::string> split(const std::string& s, const std::string& sep) {
  std::vector<std::string> out;
  size_t start = 0;
  for (size_t pos; (pos = s.find(sep, start)) != std::string::npos; start = pos + sep.size())
    out.push_back(s.substr(start, pos - start));
  out.push_back(s.substr(start));
  return out;
}

// ---------------------------------------------------------------------------- YAML reading

// A YAML map read strictly: every key must be read (finish), errors name the key path and
// the line, as config::Reader does for the configuration.
class Map {
 public:
  Map(const YAML::Node& node, std::string path) : node_(node), path_(std::move(path)) {
    if (!node.IsMap()) throw config::ConfigError(fmt::format("{}: expected a map{}", where_path(), line(node)));
    std::set<std::string> seen;
    for (const auto& kv : node)
      if (kv.first.IsScalar() && !seen.insert(kv.first.Scalar()).second)
        throw config::ConfigError(fmt::format("{}: key '{}' given twice{}", where_path(), kv.first.Scalar(),
                                              line(kv.first)));
  }
  YAML::Node get(const std::string& key) {
    used_.insert(key);
    return node_[key];
  }
  std::string string(const std::string& key, const std::string& def) {
    const YAML::Node n = get(key);
    if (!n.IsDefined() || n.IsNull()) return def;
    if (!n.IsScalar()) fail(key, "expected text", n);
    const std::string s = n.Scalar();
    if (!util::valid_utf8(s)) fail(key, "is not valid UTF-8", n);
    return s;
  }
  std::string required_string(const std::string& key) {
    const std::string s = string(key, "");
    if (s.empty()) fail(key, "is required (non-empty text)", node_);
    return s;
  }
  std::optional<double> number(const std::string& key) {
    const YAML::Node n = get(key);
    if (!n.IsDefined() || n.IsNull()) return std::nullopt;
    double v = 0;
    if (!n.IsScalar() || !YAML::convert<double>::decode(n, v) || !std::isfinite(v))
      fail(key, "expected a finite number", n);
    return v;
  }
  void finish() const {
    for (const auto& kv : node_)
      if (!used_.count(kv.first.Scalar()))
        throw config::ConfigError(fmt::format("{}: unknown key{}", key_path(kv.first.Scalar()), line(kv.first)));
  }
  [[noreturn]] void fail(const std::string& key, const std::string& what, const YAML::Node& n) const {
    throw config::ConfigError(fmt::format("{}: {}{}", key_path(key), what, line(n)));
  }
  std::string key_path(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  std::string where_path() const { return path_.empty() ? "(design)" : path_; }
  static std::string line(const YAML::Node& n) {
    const YAML::Mark m = n.Mark();
    return m.line >= 0 ? fmt::format(" (line {})", m.line + 1) : "";
  }

 private:
  YAML::Node node_;
  std::string path_;
  std::set<std::string> used_;
};

std::vector<YAML::Node> sequence(Map& m, const std::string& key, bool required) {
  const YAML::Node n = m.get(key);
  if (!n.IsDefined() || n.IsNull()) {
    if (required) m.fail(key, "is required (a list)", n);
    return {};
  }
  if (!n.IsSequence() || n.size() == 0) m.fail(key, "expected a non-empty list", n);
  return {n.begin(), n.end()};
}

// A plain scalar used as a name (a measure or level given by name alone): valid UTF-8, as every
// text of the design must be (it ends up in stats.json and the report).
std::string scalar_name(const YAML::Node& node, const std::string& path) {
  const std::string s = node.Scalar();
  if (!util::valid_utf8(s))
    throw config::ConfigError(fmt::format("{}: is not valid UTF-8{}", path, Map::line(node)));
  return s;
}

Measure read_measure(const YAML::Node& node, const std::string& path, bool rating) {
  Measure m;
  if (node.IsScalar()) {  // just a column name
    m.name = scalar_name(node, path);
    m.label = m.name;
    m.phrase = m.name;
  } else {
    Map r(node, path);
    m.name = r.required_string("name");
    m.label = r.string("label", m.name);
    std::string phrase = r.string("phrase", "");
    if (phrase.empty()) {
      phrase = m.label;
      if (!phrase.empty() && std::isupper(static_cast<unsigned char>(phrase[0])) &&
          !(phrase.size() > 1 && std::isupper(static_cast<unsigned char>(phrase[1]))))
        phrase[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(phrase[0])));
    }
    m.phrase = phrase;
    m.unit = r.string("unit", "");
    const std::string kind = r.string("kind", rating ? "ordinal" : "continuous");
    if (kind == "continuous") m.kind = MeasureKind::kContinuous;
    else if (kind == "ordinal") m.kind = MeasureKind::kOrdinal;
    else r.fail("kind", "expected continuous or ordinal, got '" + kind + "'", node["kind"]);
    const std::string better = r.string("better", "");
    if (better == "lower") m.better = Better::kLower;
    else if (better == "higher") m.better = Better::kHigher;
    else if (!better.empty() && better != "none")
      r.fail("better", "expected lower, higher or none, got '" + better + "'", node["better"]);
    m.min = r.number("min");
    m.max = r.number("max");
    r.finish();
  }
  if (rating) {
    m.integer = true;
    if (!m.min || !m.max)
      throw config::ConfigError(path + ": a rating needs its scale, `min` and `max` (e.g. 1 and 9)");
    if (*m.min != std::floor(*m.min) || *m.max != std::floor(*m.max))
      throw config::ConfigError(path + ": a rating scale's `min` and `max` must be integers");
  }
  if (m.name.empty()) throw config::ConfigError(path + ": empty measure name");
  return m;
}

}  // namespace

const Design& paper_design() {
  static const Design d = make_paper_design();
  return d;
}

void validate(const Design& d) {
  auto bad = [](const std::string& what) { throw std::invalid_argument("design: " + what); };
  if (d.factors.empty()) bad("no factor");
  std::set<std::string> names;
  size_t total = 1;
  for (const auto& f : d.factors) {
    if (f.name.empty()) bad("a factor without a name");
    if (!names.insert(f.name).second) bad("factor '" + f.name + "' given twice");
    if (f.name.find(':') != std::string::npos) bad("factor '" + f.name + "': ':' is reserved for interactions");
    if (f.levels.size() < 2) bad("factor '" + f.name + "' needs at least 2 levels");
    std::set<std::string> levels;
    for (const auto& l : f.levels) {
      if (l.name.empty()) bad("factor '" + f.name + "' has a level without a name");
      if (!levels.insert(l.name).second) bad("factor '" + f.name + "': level '" + l.name + "' given twice");
    }
    total *= f.levels.size();
    if (total > 1000) bad("more than 1000 cells");
  }
  if (d.cells.size() != total) bad(fmt::format("{} cells, expected {} (every combination of levels)", d.cells.size(), total));
  std::set<std::string> labels;
  for (size_t i = 0; i < d.cells.size(); ++i) {
    const Cell& c = d.cells[i];
    if (c.label.empty()) bad("a condition without a label");
    if (!labels.insert(c.label).second) bad("condition label '" + c.label + "' given twice");
    if (c.levels.size() != d.factors.size()) bad("condition '" + c.label + "': one level per factor expected");
    if (d.cell_of(c.levels) != static_cast<int>(i)) bad("condition '" + c.label + "' is out of order");
  }
  std::set<std::string> measures;
  for (const Measure* m : d.all_measures()) {
    if (m->name.empty()) bad("a measure without a name");
    if (!measures.insert(m->name).second) bad("measure '" + m->name + "' given twice (trials and ratings included)");
    if (m->name == "subject" || m->name == "condition" || m->name == "repetition")
      bad("measure '" + m->name + "': the name is a reserved column");
    if (m->min && m->max && !(*m->min < *m->max)) bad("measure '" + m->name + "': min must be below max");
  }
  if (d.measures.empty() && d.ratings.empty()) bad("no measure");
  if (d.separator.empty()) bad("empty separator");
}

Design design_from_yaml(const std::string& text, const std::string& origin) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw config::ConfigError(fmt::format("{}: not valid YAML: {}", origin, e.what()));
  }
  try {
    Map r(root, "");
    Design d;
    d.origin = origin;
    d.name = r.string("name", "");
    d.separator = r.string("separator", "+");
    if (d.separator.empty()) r.fail("separator", "must not be empty", root["separator"]);
    d.conditions_noun = r.string("conditions_noun", "conditions");
    const auto factors = sequence(r, "factors", true);
    for (size_t i = 0; i < factors.size(); ++i) {
      const std::string path = fmt::format("factors[{}]", i);
      Map f(factors[i], path);
      Factor fac;
      fac.name = f.required_string("name");
      fac.label = f.string("label", fac.name);
      const auto levels = sequence(f, "levels", true);
      for (size_t j = 0; j < levels.size(); ++j) {
        const std::string lp = fmt::format("{}.levels[{}]", path, j);
        Level l;
        if (levels[j].IsScalar()) {
          l.name = scalar_name(levels[j], lp);
          l.label = l.name;
        } else {
          Map lm(levels[j], lp);
          l.name = lm.required_string("name");
          l.label = lm.string("label", l.name);
          lm.finish();
        }
        if (l.name.empty()) throw config::ConfigError(lp + ": empty level name");
        if (l.name.find(d.separator) != std::string::npos)
          throw config::ConfigError(fmt::format("{}: level '{}' contains the separator '{}'", lp, l.name, d.separator));
        fac.levels.push_back(std::move(l));
      }
      if (fac.levels.size() < 2) throw config::ConfigError(path + ".levels: a factor needs at least 2 levels");
      f.finish();
      d.factors.push_back(std::move(fac));
    }
    make_cells(d);
    const auto conditions = sequence(r, "conditions", false);
    std::set<int> given;
    for (size_t i = 0; i < conditions.size(); ++i) {
      const std::string path = fmt::format("conditions[{}]", i);
      Map c(conditions[i], path);
      const YAML::Node lv = c.get("levels");
      std::optional<int> cell;
      if (lv.IsDefined() && !lv.IsNull()) {
        if (!lv.IsSequence() || lv.size() != d.factors.size())
          c.fail("levels", fmt::format("expected a list of {} level names, one per factor", d.factors.size()), lv);
        std::vector<int> levels;
        for (size_t f = 0; f < d.factors.size(); ++f) {
          const std::string name = lv[f].IsScalar() ? lv[f].Scalar() : "";
          const auto& ls = d.factors[f].levels;
          auto it = std::find_if(ls.begin(), ls.end(), [&](const Level& l) { return l.name == name; });
          if (it == ls.end())
            c.fail("levels", fmt::format("'{}' is not a level of {}", name, d.factors[f].name), lv[f]);
          levels.push_back(static_cast<int>(it - ls.begin()));
        }
        cell = d.cell_of(levels);
      }
      const std::string label = c.string("label", "");
      if (!cell) {  // matched by its default label
        if (label.empty()) c.fail("levels", "give `levels` (one per factor) or the default `label`", conditions[i]);
        cell = d.cell_index(label);
        if (!cell) c.fail("label", fmt::format("'{}' is no condition of the design (give `levels` to rename one)", label),
                          conditions[i]["label"]);
      }
      if (!given.insert(*cell).second) c.fail("levels", "this condition is given twice", conditions[i]);
      Cell& target = d.cells[static_cast<size_t>(*cell)];
      if (!label.empty()) target.label = label;
      target.colour = c.string("colour", target.colour);
      const std::string& col = target.colour;
      const bool hex = (col.size() == 7 || col.size() == 4) && col[0] == '#' &&
                       std::all_of(col.begin() + 1, col.end(), [](char ch) { return std::isxdigit(static_cast<unsigned char>(ch)); });
      if (!hex) c.fail("colour", "expected a colour as #rrggbb or #rgb, got '" + col + "'", conditions[i]["colour"]);
      c.finish();
    }
    const auto measures = sequence(r, "measures", false);
    const auto ratings = sequence(r, "ratings", false);
    const bool has_measures = r.get("measures").IsDefined(), has_ratings = r.get("ratings").IsDefined();
    if (!has_measures && !has_ratings) {
      default_measures(d);
    } else {
      for (size_t i = 0; i < measures.size(); ++i)
        d.measures.push_back(read_measure(measures[i], fmt::format("measures[{}]", i), false));
      for (size_t i = 0; i < ratings.size(); ++i)
        d.ratings.push_back(read_measure(ratings[i], fmt::format("ratings[{}]", i), true));
    }
    r.finish();
    try {
      validate(d);
    } catch (const std::invalid_argument& e) {
      throw config::ConfigError(e.what());
    }
    return d;
  } catch (const config::ConfigError& e) {
    throw config::ConfigError(fmt::format("{}: {}", origin, e.what()));
  }
}

Design load_design(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw config::ConfigError(fmt::format("{}: cannot open the design file", file.string()));
  std::stringstream text;
  text << in.rdbuf();
  return design_from_yaml(text.str(), file.string());
}

Design infer_design(const std::vector<std::string>& labels_in) {
  std::vector<std::string> labels = labels_in;
  std::sort(labels.begin(), labels.end());
  labels.erase(std::unique(labels.begin(), labels.end()), labels.end());
  const Design& paper = paper_design();
  size_t in_paper = 0;
  for (const auto& l : labels)
    if (paper.cell_index(l)) ++in_paper;
  if (in_paper == labels.size() && !labels.empty()) return paper;
  if (in_paper > 0) {
    std::string others;
    for (const auto& l : labels)
      if (!paper.cell_index(l)) others += (others.empty() ? "'" : ", '") + l + "'";
    throw std::invalid_argument(fmt::format(
        "the conditions mix the paper's ({}) with {}: give a design file (--design) for another design",
        fmt::join(paper.cell_labels(), ", "), others));
  }
  if (labels.size() < 2) throw std::invalid_argument("fewer than 2 conditions in the data");
  std::sort(labels.begin(), labels.end(), natural_less);

  Design d;
  d.origin = "data";
  default_measures(d);
  // k factors when every label splits into k parts and the labels are all the combinations.
  const size_t k = split(labels[0], "+").size();
  bool factorial = k >= 2;
  std::vector<std::vector<std::string>> levels(k);
  for (const auto& l : labels) {
    const auto parts = split(l, "+");
    if (parts.size() != k) factorial = false;
    if (!factorial) break;
    for (size_t f = 0; f < k; ++f) {
      if (parts[f].empty()) factorial = false;
      if (std::find(levels[f].begin(), levels[f].end(), parts[f]) == levels[f].end()) levels[f].push_back(parts[f]);
    }
  }
  if (factorial) {
    size_t total = 1;
    for (auto& lv : levels) {
      if (lv.size() < 2) factorial = false;
      total *= lv.size();
    }
    factorial = factorial && total == labels.size();
  }
  if (factorial) {
    for (size_t f = 0; f < k; ++f) {
      std::sort(levels[f].begin(), levels[f].end(), natural_less);
      Factor fac;
      fac.name = fmt::format("factor{}", f + 1);
      fac.label = fmt::format("factor {}", f + 1);
      for (const auto& l : levels[f]) fac.levels.push_back({l, l});
      d.factors.push_back(std::move(fac));
    }
    d.name = fmt::format("{} factors from the condition labels", k);
  } else {
    Factor fac{"condition", "condition", {}};
    for (const auto& l : labels) fac.levels.push_back({l, l});
    d.factors.push_back(std::move(fac));
    d.name = "one factor from the condition labels";
  }
  make_cells(d);
  validate(d);
  return d;
}

std::string to_string(MeasureKind kind) { return kind == MeasureKind::kOrdinal ? "ordinal" : "continuous"; }
std::string to_string(Better b) {
  return b == Better::kLower ? "lower" : b == Better::kHigher ? "higher" : "none";
}

nlohmann::json to_json(const Design& d) {
  using nlohmann::json;
  json j;
  j["name"] = d.name;
  j["origin"] = d.origin;
  j["separator"] = d.separator;
  j["conditions_noun"] = d.conditions_noun;
  j["factors"] = json::array();
  for (const auto& f : d.factors) {
    json levels = json::array();
    for (const auto& l : f.levels) levels.push_back({{"name", l.name}, {"label", l.label}});
    j["factors"].push_back({{"name", f.name}, {"label", f.label}, {"levels", levels}});
  }
  j["conditions"] = json::array();
  for (const auto& c : d.cells) {
    json levels = json::array();
    for (size_t f = 0; f < d.factors.size(); ++f) levels.push_back(d.factors[f].levels[static_cast<size_t>(c.levels[f])].name);
    j["conditions"].push_back({{"label", c.label}, {"levels", levels}, {"colour", c.colour}});
  }
  auto measure = [](const Measure& m, const char* source) {
    json x = {{"name", m.name}, {"label", m.label}, {"phrase", m.phrase}, {"unit", m.unit},
              {"kind", to_string(m.kind)}, {"better", to_string(m.better)}, {"source", source}};
    x["min"] = m.min ? json(*m.min) : json();
    x["max"] = m.max ? json(*m.max) : json();
    return x;
  };
  j["measures"] = json::array();
  for (const auto& m : d.measures) j["measures"].push_back(measure(m, "trials"));
  for (const auto& m : d.ratings) j["measures"].push_back(measure(m, "ratings"));
  return j;
}

}  // namespace nudge::stats
