// CSV readers for study data. Tokenising is done by libcsv (RFC 4180, strict mode); this file
// checks the header and every cell and reports problems as "file:line: message".
#include "nudge/stats/input.hpp"

#include <csv.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <tuple>
#include <map>
#include <set>
#include <sstream>

#include <fmt/format.h>

#include "nudge/util/utf8.hpp"

namespace nudge::stats {

std::optional<int> condition_index(std::string_view label) {
  for (int i = 0; i < kNumConditions; ++i)
    if (kConditions[i] == label) return i;
  return std::nullopt;
}

namespace {

struct Record {
  int line = 0;
  std::vector<std::string> fields;
};

struct Tokenizer {
  int line = 0;
  int record_line = 0;
  std::vector<std::string> fields;
  std::vector<Record> records;
};

void on_field(void* s, size_t len, void* data) {
  static_cast<Tokenizer*>(data)->fields.emplace_back(static_cast<const char*>(s), len);
}

void on_record(int, void* data) {
  auto* t = static_cast<Tokenizer*>(data);
  // A line holding only blanks comes out as one empty field: treat it like an empty line.
  if (!(t->fields.size() == 1 && t->fields[0].empty()))
    t->records.push_back({t->record_line, std::move(t->fields)});
  t->fields.clear();
}

// Splits the whole stream into records, each tagged with the line it starts on.
std::vector<Record> tokenize(std::istream& in, const std::string& source) {
  csv_parser parser;
  if (csv_init(&parser, CSV_STRICT | CSV_STRICT_FINI) != 0)
    throw InputError(fmt::format("{}: cannot initialise the CSV parser", source));
  Tokenizer tok;
  std::string text;
  auto fail = [&](int line, int open_since = 0) {
    std::string what = csv_strerror(csv_error(&parser));
    csv_free(&parser);
    if (open_since > 0 && open_since < line)
      what += fmt::format(", in the quoted field opened on line {}", open_since);
    throw InputError(fmt::format("{}:{}: malformed CSV ({})", source, line, what));
  };
  // Lines end in LF, CRLF or a lone CR (old Mac files): each counts as one line, so every
  // record carries the line it starts on and no data row can share the header's line.
  // Whether a quoted field is open at the end of the lines fed so far, and the line it opened
  // on: RFC 4180 escapes a quote by doubling it, so each line flips the state once per odd
  // number of quotes (strict libcsv rejects a quote inside an unquoted field on its own).
  bool in_quote = false;
  int quote_line = 0;
  auto feed = [&](std::string_view line) {
    ++tok.line;
    if (!in_quote) tok.record_line = tok.line;  // a record starts here, even a multi-line one
    const int open_since = in_quote ? quote_line : 0;
    const bool odd_quotes = std::count(line.begin(), line.end(), '"') % 2 == 1;
    if (odd_quotes && !in_quote) quote_line = tok.line;
    in_quote = in_quote != odd_quotes;
    std::string chunk(line);
    chunk.push_back('\n');
    if (csv_parse(&parser, chunk.data(), chunk.size(), on_field, on_record, &tok) != chunk.size())
      fail(tok.line, open_since);
  };
  bool first = true;
  while (std::getline(in, text)) {
    if (first && text.rfind("\xEF\xBB\xBF", 0) == 0) text.erase(0, 3);  // UTF-8 BOM
    first = false;
    if (!text.empty() && text.back() == '\r') text.pop_back();
    std::string_view rest(text);
    for (size_t cr; (cr = rest.find('\r')) != std::string_view::npos; rest.remove_prefix(cr + 1))
      feed(rest.substr(0, cr));
    feed(rest);
  }
  if (in.bad()) {
    csv_free(&parser);
    throw InputError(fmt::format("{}: read error", source));
  }
  if (in_quote) {  // report where the field began, not the end of the file
    csv_free(&parser);
    throw InputError(fmt::format("{}:{}: malformed CSV (a quoted field opened on line {} is "
                                 "never closed)", source, quote_line, quote_line));
  }
  if (csv_fini(&parser, on_field, on_record, &tok) != 0) fail(tok.line);
  csv_free(&parser);
  return std::move(tok.records);
}

// Header handling: columns are looked up by name, others are ignored.
struct Table {
  std::string source;
  std::vector<Record> rows;  // data rows (header removed)
  std::map<std::string, size_t> pos;  // field index by column name
  int header_line = 1;
  size_t width = 0;  // number of header fields
  std::string header_names;

  std::optional<size_t> find(const std::string& name) const {
    auto it = pos.find(name);
    if (it == pos.end()) return std::nullopt;
    return it->second;
  }
  [[noreturn]] void missing(const std::string& name, const std::vector<std::string>& required) const {
    throw InputError(fmt::format("{}:{}: missing column '{}' (header must name: {})", source, header_line, name,
                                 fmt::join(required, ",")));
  }
};

Table open_table(std::istream& in, const std::string& source) {
  Table t;
  t.source = source;
  auto recs = tokenize(in, source);
  if (recs.empty()) throw InputError(fmt::format("{}:1: empty file (expected a header)", source));
  const Record& header = recs.front();
  t.header_line = header.line;
  t.width = header.fields.size();
  for (size_t i = 0; i < header.fields.size(); ++i) {
    const auto& name = header.fields[i];
    if (name.empty())
      throw InputError(fmt::format("{}:{}: empty column name in the header (column {})", source,
                                   header.line, i + 1));
    if (!t.pos.emplace(name, i).second)
      throw InputError(fmt::format("{}:{}: duplicate column '{}'", source, header.line, name));
  }
  t.rows.assign(std::make_move_iterator(recs.begin() + 1), std::make_move_iterator(recs.end()));
  return t;
}

void check_rows(const Table& t) {
  if (t.rows.empty()) throw InputError(fmt::format("{}:{}: no data rows", t.source, t.header_line + 1));
  for (const auto& r : t.rows)
    if (r.fields.size() != t.width)
      throw InputError(fmt::format("{}:{}: expected {} fields as in the header, found {}", t.source,
                                   r.line, t.width, r.fields.size()));
}

// Cell accessors: each names file, line and column in its error.
struct CellReader {
  const Table& t;
  const Record& r;

  const std::string& raw(size_t col) const { return r.fields[col]; }
  std::string name_of(size_t col) const {
    for (const auto& [n, i] : t.pos)
      if (i == col) return n;
    return "?";
  }
  const std::string& text(size_t col) const {
    const std::string& s = r.fields[col];
    if (s.empty())
      throw InputError(fmt::format("{}:{}: missing value for '{}'", t.source, r.line, name_of(col)));
    for (unsigned char ch : s)
      if (ch < 0x20 || ch == 0x7f) bad(col, "contains a control character");
    if (!util::valid_utf8(s)) bad(col, "is not valid UTF-8");  // it ends up in stats.json
    return s;
  }
  [[noreturn]] void bad(size_t col, std::string_view why) const {
    std::string shown = r.fields[col];
    for (auto& ch : shown)
      if (static_cast<unsigned char>(ch) < 0x20 || ch == 0x7f) ch = '?';
    if (shown.size() > 40) shown = shown.substr(0, 37) + "...";
    if (!util::valid_utf8(shown))  // the message must stay valid text (it may end up in JSON)
      for (auto& ch : shown)
        if (static_cast<unsigned char>(ch) >= 0x80) ch = '?';
    throw InputError(fmt::format("{}:{}: '{}' {}: '{}'", t.source, r.line, name_of(col), why, shown));
  }
  double number(size_t col) const {
    const std::string& s = text(col);
    double v = 0;
    auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec == std::errc::result_out_of_range) bad(col, "is out of range");
    if (ec != std::errc() || end != s.data() + s.size()) bad(col, "is not a number");
    if (!std::isfinite(v)) bad(col, "must be finite");
    return v;
  }
  long integer(size_t col, long lo, long hi) const {
    const std::string& s = text(col);
    long v = 0;
    auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec == std::errc::result_out_of_range) bad(col, fmt::format("must be in {}..{}", lo, hi));
    if (ec != std::errc() || end != s.data() + s.size()) bad(col, "is not an integer");
    if (v < lo || v > hi) bad(col, fmt::format("must be in {}..{}", lo, hi));
    return v;
  }
  // A measure's value: NA (missing, NaN) or a finite number within the measure's range.
  double value(size_t col, const Measure& m) const {
    if (r.fields[col] == "NA") return std::numeric_limits<double>::quiet_NaN();
    if (m.integer && m.min && m.max) return static_cast<double>(integer(col, std::lround(*m.min), std::lround(*m.max)));
    const double v = number(col);
    if (m.integer && v != std::floor(v)) bad(col, "is not an integer");
    if (m.min && v < *m.min) bad(col, fmt::format("must be >= {}", *m.min));
    if (m.max && v > *m.max) bad(col, fmt::format("must be <= {}", *m.max));
    return v;
  }
};

std::ifstream open_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot open file", path.string()));
  return in;
}

template <typename Key>
void check_unique(std::map<Key, int>& seen, const Key& key, const std::string& source, int line,
                  std::string_view what) {
  auto [it, fresh] = seen.emplace(key, line);
  if (!fresh)
    throw InputError(fmt::format("{}:{}: duplicate {} (first given on line {})", source, line,
                                 what, it->second));
}

// How a file names the condition of a row: a `condition` column holding the cell label, or
// one column per factor holding the level names.
struct ConditionColumns {
  std::optional<size_t> label;
  std::vector<size_t> factors;
  std::vector<std::string> names() const {
    return label ? std::vector<std::string>{"condition"} : std::vector<std::string>{};
  }
};

ConditionColumns condition_columns(const Table& t, const Design* d, const std::vector<std::string>& required) {
  ConditionColumns c;
  if ((c.label = t.find("condition"))) return c;
  if (d) {
    for (const auto& f : d->factors) {
      auto col = t.find(f.name);
      if (!col) t.missing("condition", required);  // neither form
      c.factors.push_back(*col);
    }
    return c;
  }
  t.missing("condition", required);
}

std::string known(const Design& d) { return fmt::format("{}", fmt::join(d.cell_labels(), ", ")); }

int condition_of(const CellReader& c, const ConditionColumns& cols, const Design& d, const std::string& hint = "") {
  if (cols.label) {
    auto i = d.cell_index(c.text(*cols.label));
    if (!i) c.bad(*cols.label, fmt::format("is not a known condition ({}){}", known(d), hint));
    return *i;
  }
  std::vector<int> levels;
  for (size_t f = 0; f < d.factors.size(); ++f) {
    const std::string& name = c.text(cols.factors[f]);
    const auto& ls = d.factors[f].levels;
    auto it = std::find_if(ls.begin(), ls.end(), [&](const Level& l) { return l.name == name; });
    if (it == ls.end()) {
      std::vector<std::string> names;
      for (const auto& l : ls) names.push_back(l.name);
      c.bad(cols.factors[f], fmt::format("is not a level of {} ({})", d.factors[f].name, fmt::join(names, ", ")));
    }
    levels.push_back(static_cast<int>(it - ls.begin()));
  }
  return d.cell_of(levels);
}

std::vector<size_t> measure_columns(const Table& t, const std::vector<Measure>& ms, const std::vector<std::string>& required) {
  std::vector<size_t> cols;
  for (const auto& m : ms) {
    auto c = t.find(m.name);
    if (!c) t.missing(m.name, required);
    cols.push_back(*c);
  }
  return cols;
}

}  // namespace

Trials read_trials(std::istream& in, const std::string& source, const std::optional<Design>& given) {
  Table t = open_table(in, source);
  // The design: given, else from the labels of the condition column.
  Design design;
  std::string hint;
  if (given) {
    design = *given;
  } else {
    std::vector<std::string> required{"subject", "condition", "repetition"};
    for (const auto& m : paper_design().measures) required.push_back(m.name);
    if (!t.find("condition")) t.missing("condition", required);
    const size_t col = *t.find("condition");
    std::vector<std::string> labels;
    bool any_paper = false;
    for (const auto& r : t.rows)
      if (col < r.fields.size() && !r.fields[col].empty()) {
        labels.push_back(r.fields[col]);
        any_paper = any_paper || condition_index(r.fields[col]).has_value();
      }
    if (any_paper || labels.empty()) {
      design = paper_design();  // unknown labels beside the paper's: an error on their line
      hint = "; for another design give a design file (--design)";
    } else {
      try {
        design = infer_design(labels);
      } catch (const std::invalid_argument& e) {
        throw InputError(fmt::format("{}: {}", source, e.what()));
      }
    }
  }
  std::vector<std::string> required{"subject"};
  if (t.find("condition") || !given) required.push_back("condition");
  else
    for (const auto& f : design.factors) required.push_back(f.name);
  if (!design.measures.empty()) required.push_back("repetition");
  for (const auto& m : design.measures) required.push_back(m.name);

  const auto subject = t.find("subject");
  if (!subject) t.missing("subject", required);
  const ConditionColumns cond = condition_columns(t, &design, required);
  const std::optional<size_t> rep = t.find("repetition");  // optional: rows are numbered without it
  const std::vector<size_t> cols = measure_columns(t, design.measures, required);
  check_rows(t);

  Trials out;
  out.source = source;
  std::map<std::tuple<std::string, int, long>, int> seen;
  std::map<std::pair<std::string, int>, int> count;
  for (const auto& r : t.rows) {
    CellReader c{t, r};
    TrialRow row;
    row.subject = c.text(*subject);
    row.condition = condition_of(c, cond, design, hint);
    row.repetition = rep ? static_cast<int>(c.integer(*rep, 1, 1000000)) : ++count[{row.subject, row.condition}];
    for (size_t m = 0; m < cols.size(); ++m) row.values.push_back(c.value(cols[m], design.measures[m]));
    row.line = r.line;
    check_unique(seen, std::tuple{row.subject, row.condition, long{row.repetition}}, source, r.line,
                 fmt::format("trial (subject {}, {}, repetition {})", row.subject,
                             design.cells[static_cast<size_t>(row.condition)].label, row.repetition));
    out.rows.push_back(std::move(row));
  }
  out.design = std::move(design);
  return out;
}

Likert read_likert(std::istream& in, const std::string& source, const Design& design) {
  Table t = open_table(in, source);
  std::vector<std::string> required{"subject"};
  if (t.find("condition")) required.push_back("condition");
  else
    for (const auto& f : design.factors) required.push_back(f.name);
  for (const auto& m : design.ratings) required.push_back(m.name);
  const auto subject = t.find("subject");
  if (!subject) t.missing("subject", required);
  const ConditionColumns cond = condition_columns(t, &design, required);
  const std::vector<size_t> cols = measure_columns(t, design.ratings, required);
  check_rows(t);
  Likert out;
  out.source = source;
  out.design = design;
  std::map<std::pair<std::string, int>, int> seen;
  for (const auto& r : t.rows) {
    CellReader c{t, r};
    LikertRow row;
    row.subject = c.text(*subject);
    row.condition = condition_of(c, cond, design);
    for (size_t m = 0; m < cols.size(); ++m) row.values.push_back(c.value(cols[m], design.ratings[m]));
    row.line = r.line;
    check_unique(seen, std::pair{row.subject, row.condition}, source, r.line,
                 fmt::format("rating (subject {}, {})", row.subject,
                             design.cells[static_cast<size_t>(row.condition)].label));
    out.rows.push_back(std::move(row));
  }
  return out;
}

Preferences read_preferences(std::istream& in, const std::string& source, const Design& design) {
  Table t = open_table(in, source);
  const std::vector<std::string> required{"subject", "preferred"};
  const auto subject = t.find("subject"), preferred = t.find("preferred");
  if (!subject) t.missing("subject", required);
  if (!preferred) t.missing("preferred", required);
  check_rows(t);
  Preferences out;
  out.source = source;
  out.design = design;
  std::map<std::string, int> seen;
  const ConditionColumns cols{preferred, {}};
  for (const auto& r : t.rows) {
    CellReader c{t, r};
    PreferenceRow row{c.text(*subject), condition_of(c, cols, design), r.line};
    check_unique(seen, row.subject, source, r.line, fmt::format("preference of subject {}", row.subject));
    out.rows.push_back(std::move(row));
  }
  return out;
}

Trials read_trials(const std::filesystem::path& path, const std::optional<Design>& design) {
  auto in = open_file(path);
  return read_trials(in, path.string(), design);
}
Likert read_likert(const std::filesystem::path& path, const Design& design) {
  auto in = open_file(path);
  return read_likert(in, path.string(), design);
}
Preferences read_preferences(const std::filesystem::path& path, const Design& design) {
  auto in = open_file(path);
  return read_preferences(in, path.string(), design);
}

}  // namespace nudge::stats
