// CSV readers for study data. Tokenising is done by libcsv (RFC 4180, strict mode); this file
// checks the header and every cell and reports problems as "file:line: message".
#include "nudge/stats/input.hpp"

#include <csv.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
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

// Header handling: required columns are looked up by name, others are ignored.
struct Table {
  std::string source;
  std::vector<Record> rows;      // data rows (header removed)
  std::vector<size_t> column;    // field index of each required column
  std::vector<std::string> names;
  size_t width = 0;              // number of header fields
};

Table open_table(std::istream& in, const std::string& source, std::vector<std::string> required) {
  Table t;
  t.source = source;
  t.names = std::move(required);
  auto recs = tokenize(in, source);
  if (recs.empty()) throw InputError(fmt::format("{}:1: empty file (expected a header)", source));
  const Record& header = recs.front();
  t.width = header.fields.size();
  std::map<std::string, size_t> pos;
  for (size_t i = 0; i < header.fields.size(); ++i) {
    const auto& name = header.fields[i];
    if (name.empty())
      throw InputError(fmt::format("{}:{}: empty column name in the header (column {})", source,
                                   header.line, i + 1));
    if (!pos.emplace(name, i).second)
      throw InputError(fmt::format("{}:{}: duplicate column '{}'", source, header.line, name));
  }
  for (const auto& name : t.names) {
    auto it = pos.find(name);
    if (it == pos.end())
      throw InputError(fmt::format("{}:{}: missing column '{}' (header must name: {})", source,
                                   header.line, name, fmt::join(t.names, ",")));
    t.column.push_back(it->second);
  }
  t.rows.assign(std::make_move_iterator(recs.begin() + 1), std::make_move_iterator(recs.end()));
  if (t.rows.empty()) throw InputError(fmt::format("{}:{}: no data rows", source, header.line + 1));
  for (const auto& r : t.rows)
    if (r.fields.size() != t.width)
      throw InputError(fmt::format("{}:{}: expected {} fields as in the header, found {}", source,
                                   r.line, t.width, r.fields.size()));
  return t;
}

// Cell accessors: each names file, line and column in its error.
struct Cell {
  const Table& t;
  const Record& r;

  const std::string& text(size_t k) const {
    const std::string& s = r.fields[t.column[k]];
    if (s.empty())
      throw InputError(fmt::format("{}:{}: missing value for '{}'", t.source, r.line, t.names[k]));
    for (unsigned char ch : s)
      if (ch < 0x20 || ch == 0x7f) bad(k, "contains a control character");
    if (!util::valid_utf8(s)) bad(k, "is not valid UTF-8");  // it ends up in stats.json
    return s;
  }
  [[noreturn]] void bad(size_t k, std::string_view why) const {
    std::string shown = r.fields[t.column[k]];
    for (auto& ch : shown)
      if (static_cast<unsigned char>(ch) < 0x20 || ch == 0x7f) ch = '?';
    if (shown.size() > 40) shown = shown.substr(0, 37) + "...";
    if (!util::valid_utf8(shown))  // the message must stay valid text (it may end up in JSON)
      for (auto& ch : shown)
        if (static_cast<unsigned char>(ch) >= 0x80) ch = '?';
    throw InputError(fmt::format("{}:{}: '{}' {}: '{}'", t.source, r.line, t.names[k], why, shown));
  }
  double number(size_t k) const {
    const std::string& s = text(k);
    double v = 0;
    auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec == std::errc::result_out_of_range) bad(k, "is out of range");
    if (ec != std::errc() || end != s.data() + s.size()) bad(k, "is not a number");
    if (!std::isfinite(v)) bad(k, "must be finite");
    return v;
  }
  double nonnegative(size_t k) const {
    double v = number(k);
    if (v < 0) bad(k, "must be >= 0");
    return v;
  }
  long integer(size_t k, long lo, long hi) const {
    const std::string& s = text(k);
    long v = 0;
    auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec == std::errc::result_out_of_range) bad(k, fmt::format("must be in {}..{}", lo, hi));
    if (ec != std::errc() || end != s.data() + s.size()) bad(k, "is not an integer");
    if (v < lo || v > hi) bad(k, fmt::format("must be in {}..{}", lo, hi));
    return v;
  }
  int condition(size_t k) const {
    auto c = condition_index(text(k));
    if (!c) bad(k, fmt::format("is not a known condition ({})", fmt::join(kConditions, ", ")));
    return *c;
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

}  // namespace

Trials read_trials(std::istream& in, const std::string& source) {
  Table t = open_table(in, source, {"subject", "condition", "repetition", "time", "length", "angle"});
  Trials out;
  out.source = source;
  std::map<std::tuple<std::string, int, long>, int> seen;
  for (const auto& r : t.rows) {
    Cell c{t, r};
    TrialRow row;
    row.subject = c.text(0);
    row.condition = c.condition(1);
    row.repetition = static_cast<int>(c.integer(2, 1, 1000000));
    row.time_s = c.nonnegative(3);
    row.length_m = c.nonnegative(4);
    row.angle_rad = c.nonnegative(5);
    row.line = r.line;
    check_unique(seen, std::tuple{row.subject, row.condition, long{row.repetition}}, source, r.line,
                 fmt::format("trial (subject {}, {}, repetition {})", row.subject,
                             kConditions[row.condition], row.repetition));
    out.rows.push_back(std::move(row));
  }
  return out;
}

Likert read_likert(std::istream& in, const std::string& source) {
  Table t = open_table(in, source, {"subject", "condition", "likert"});
  Likert out;
  out.source = source;
  std::map<std::pair<std::string, int>, int> seen;
  for (const auto& r : t.rows) {
    Cell c{t, r};
    LikertRow row;
    row.subject = c.text(0);
    row.condition = c.condition(1);
    row.rating = static_cast<int>(c.integer(2, 1, 9));
    row.line = r.line;
    check_unique(seen, std::pair{row.subject, row.condition}, source, r.line,
                 fmt::format("rating (subject {}, {})", row.subject, kConditions[row.condition]));
    out.rows.push_back(std::move(row));
  }
  return out;
}

Preferences read_preferences(std::istream& in, const std::string& source) {
  Table t = open_table(in, source, {"subject", "preferred"});
  Preferences out;
  out.source = source;
  std::map<std::string, int> seen;
  for (const auto& r : t.rows) {
    Cell c{t, r};
    PreferenceRow row{c.text(0), c.condition(1), r.line};
    check_unique(seen, row.subject, source, r.line,
                 fmt::format("preference of subject {}", row.subject));
    out.rows.push_back(std::move(row));
  }
  return out;
}

Trials read_trials(const std::filesystem::path& path) {
  auto in = open_file(path);
  return read_trials(in, path.string());
}
Likert read_likert(const std::filesystem::path& path) {
  auto in = open_file(path);
  return read_likert(in, path.string());
}
Preferences read_preferences(const std::filesystem::path& path) {
  auto in = open_file(path);
  return read_preferences(in, path.string());
}

}  // namespace nudge::stats
