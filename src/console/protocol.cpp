#include "nudge/console/protocol.hpp"

#include <cmath>
#include <initializer_list>
#include <set>
#include <string>
#include <vector>
#include <nlohmann/json.hpp>

#include "nudge/control/condition.hpp"

namespace nudge::console {

using nlohmann::json;

std::string_view to_string(RejectReason r) {
  switch (r) {
    case RejectReason::kOversized: return "oversized";
    case RejectReason::kBadJson: return "bad_json";
    case RejectReason::kNotObject: return "not_object";
    case RejectReason::kUnknownType: return "unknown_type";
    case RejectReason::kBadField: return "bad_field";
    case RejectReason::kNonFinite: return "non_finite";
    case RejectReason::kOutOfRange: return "out_of_range";
    case RejectReason::kDuplicateKey: return "duplicate_key";
    case RejectReason::kCount: break;
  }
  return "?";
}

std::uint64_t DropCounters::total() const noexcept {
  std::uint64_t n = 0;
  for (const auto& c : c_) n += c.load(std::memory_order_relaxed);
  return n;
}

bool valid_subject_id(std::string_view id) {
  if (id.empty() || id.size() > kMaxSubjectIdChars) return false;
  for (char ch : id) {
    const bool ok = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') || ch == '_' ||
                    ch == '-';
    if (!ok) return false;
  }
  return true;
}

namespace {

struct Reject {
  RejectReason reason;
  std::string detail;
};

// Every key of the object must be one of `allowed` ("type" always is).
void only_keys(const json& j, std::initializer_list<std::string_view> allowed) {
  for (const auto& [k, v] : j.items()) {
    if (k == "type") continue;
    bool ok = false;
    for (auto a : allowed) ok = ok || (k == a);
    if (!ok) throw Reject{RejectReason::kBadField, "unexpected field '" + k + "'"};
  }
}

const json& field(const json& j, const char* key) {
  auto it = j.find(key);
  if (it == j.end()) throw Reject{RejectReason::kBadField, std::string("missing field '") + key + "'"};
  return *it;
}

double number(const json& v, const char* key, double lo, double hi) {
  if (!v.is_number()) throw Reject{RejectReason::kBadField, std::string("'") + key + "' is not a number"};
  const double x = v.get<double>();
  if (!std::isfinite(x)) throw Reject{RejectReason::kNonFinite, std::string("'") + key + "' is not finite"};
  if (x < lo || x > hi) throw Reject{RejectReason::kOutOfRange, std::string("'") + key + "' out of range"};
  return x;
}

bool boolean(const json& j, const char* key, bool fallback) {
  auto it = j.find(key);
  if (it == j.end()) return fallback;
  if (!it->is_boolean()) throw Reject{RejectReason::kBadField, std::string("'") + key + "' is not a boolean"};
  return it->get<bool>();
}

std::string condition_label(const json& j) {
  const json& v = field(j, "condition");
  if (!v.is_string()) throw Reject{RejectReason::kBadField, "'condition' is not a string"};
  const auto s = v.get<std::string>();
  try {
    return control::to_string(control::parse_condition(s));
  } catch (const std::exception&) {
    throw Reject{RejectReason::kOutOfRange, "unknown condition"};
  }
}

ClientMessage decode(const json& j) {
  if (!j.is_object()) throw Reject{RejectReason::kNotObject, "message is not a JSON object"};
  auto t = j.find("type");
  if (t == j.end() || !t->is_string()) throw Reject{RejectReason::kBadField, "missing 'type'"};
  const auto& type = t->get_ref<const std::string&>();

  if (type == "input") {
    only_keys(j, {"seq", "axes", "clutch", "gripper"});
    InputMsg m;
    m.seq = static_cast<std::uint64_t>(number(field(j, "seq"), "seq", 0.0, 9.0e15));
    const json& a = field(j, "axes");
    if (!a.is_array() || a.size() != 6) throw Reject{RejectReason::kBadField, "'axes' must be an array of 6"};
    for (std::size_t i = 0; i < 6; ++i) m.axes[i] = number(a[i], "axes", -1.0, 1.0);
    m.clutch = boolean(j, "clutch", false);
    m.gripper_close = boolean(j, "gripper", false);
    return m;
  }
  if (type == "request_control") { only_keys(j, {}); return RequestControlMsg{}; }
  if (type == "release_control") { only_keys(j, {}); return ReleaseControlMsg{}; }
  if (type == "ping") {
    only_keys(j, {"t"});
    return PingMsg{number(field(j, "t"), "t", -1e15, 1e15)};
  }
  if (type == "study_begin") {
    only_keys(j, {"subject"});
    const json& s = field(j, "subject");
    if (!s.is_string()) throw Reject{RejectReason::kBadField, "'subject' is not a string"};
    StudyBeginMsg m{s.get<std::string>()};
    if (!valid_subject_id(m.subject))
      throw Reject{RejectReason::kOutOfRange, "subject id must be 1-32 characters of [A-Za-z0-9_-]"};
    return m;
  }
  if (type == "training") {
    only_keys(j, {"start"});
    return TrainingMsg{boolean(j, "start", true)};
  }
  if (type == "trial_start") { only_keys(j, {}); return TrialStartMsg{}; }
  if (type == "trial_stop") { only_keys(j, {}); return TrialStopMsg{}; }
  if (type == "reset_robot") { only_keys(j, {}); return ResetRobotMsg{}; }
  if (type == "acknowledge") { only_keys(j, {}); return AcknowledgeMsg{}; }
  if (type == "stop") { only_keys(j, {}); return StopMsg{}; }
  if (type == "resume") { only_keys(j, {}); return ResumeMsg{}; }
  if (type == "take_control") { only_keys(j, {}); return TakeControlMsg{}; }
  if (type == "likert") {
    only_keys(j, {"condition", "value"});
    LikertMsg m;
    m.condition = condition_label(j);
    const json& v = field(j, "value");
    if (!v.is_number_integer()) {
      if (v.is_number_float() && !std::isfinite(v.get<double>()))
        throw Reject{RejectReason::kNonFinite, "'value' is not finite"};
      throw Reject{RejectReason::kBadField, "'value' must be an integer"};
    }
    // A huge unsigned value would wrap to a small negative int64: check it as unsigned.
    if (v.is_number_unsigned() && v.get<std::uint64_t>() > 4)
      throw Reject{RejectReason::kOutOfRange, "'value' must be in -4..4"};
    const auto x = v.get<std::int64_t>();
    if (x < -4 || x > 4) throw Reject{RejectReason::kOutOfRange, "'value' must be in -4..4"};
    m.value = static_cast<int>(x);
    return m;
  }
  if (type == "preference") {
    only_keys(j, {"condition"});
    return PreferenceMsg{condition_label(j)};
  }
  throw Reject{RejectReason::kUnknownType, "unknown message type '" + type.substr(0, 32) + "'"};
}

}  // namespace

ParseResult parse_client_message(std::string_view text) {
  ParseResult r;
  if (text.size() > kMaxClientMessageBytes) {
    r.reason = RejectReason::kOversized;
    r.detail = "message of " + std::to_string(text.size()) + " bytes";
    return r;
  }
  // A key given twice in one object: nlohmann keeps the last, other parsers the first, so
  // what a page meant and what the server reads could differ. Refused.
  std::vector<std::set<std::string>> keys;
  bool duplicate = false;
  const json::parser_callback_t cb = [&](int, json::parse_event_t e, json& parsed) {
    if (e == json::parse_event_t::object_start) {
      keys.emplace_back();
    } else if (e == json::parse_event_t::object_end) {
      if (!keys.empty()) keys.pop_back();
    } else if (e == json::parse_event_t::key && !keys.empty()) {
      if (!keys.back().insert(parsed.get<std::string>()).second) duplicate = true;
    }
    return true;
  };
  json j = json::parse(text.begin(), text.end(), cb, /*allow_exceptions=*/false);
  if (j.is_discarded()) {
    r.reason = RejectReason::kBadJson;
    r.detail = "not valid JSON";
    return r;
  }
  if (duplicate) {
    r.reason = RejectReason::kDuplicateKey;
    r.detail = "a key given twice in one object";
    return r;
  }
  try {
    r.message = decode(j);
  } catch (const Reject& e) {
    r.reason = e.reason;
    r.detail = e.detail;
  } catch (const std::exception& e) {  // json type errors not caught above
    r.reason = RejectReason::kBadField;
    r.detail = e.what();
  }
  return r;
}

}  // namespace nudge::console
