// Browser -> server WebSocket messages (console::parse_client_message). Never throws; an
// accepted message satisfies docs/console.md: axes finite in [-1, 1], subject ids valid,
// Likert values -4..4, conditions among the paper's four, frames <= 4096 bytes; a rejected
// one has a reason. Re-serialising an accepted input message parses to the same values.
#include <cstdio>
#include <string_view>
#include <variant>

#include "fuzz_common.hpp"
#include "nudge/console/protocol.hpp"

namespace {

bool known_condition(const std::string& c) {
  return c == "S+PV" || c == "S+VV" || c == "T+PV" || c == "T+VV";
}

}  // namespace

int nudge_fuzz_console_protocol(const std::uint8_t* data, std::size_t size) {
  using namespace nudge;
  const std::string text = fuzz::as_string(data, size);
  console::ParseResult r = console::parse_client_message(text);
  if (!r.message) {
    NUDGE_FUZZ_CHECK(r.reason != console::RejectReason::kCount, "rejected without a reason");
    return 0;
  }
  NUDGE_FUZZ_CHECK(size <= console::kMaxClientMessageBytes, "oversized frame accepted");
  const auto& m = *r.message;
  if (const auto* in = std::get_if<console::InputMsg>(&m)) {
    for (double a : in->axes) NUDGE_FUZZ_CHECK(std::isfinite(a) && a >= -1.0 && a <= 1.0, "axis out of range");
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  R"({"type":"input","seq":%llu,"axes":[%.17g,%.17g,%.17g,%.17g,%.17g,%.17g],"clutch":%s,"gripper":%s})",
                  static_cast<unsigned long long>(in->seq), in->axes[0], in->axes[1], in->axes[2], in->axes[3],
                  in->axes[4], in->axes[5], in->clutch ? "true" : "false", in->gripper_close ? "true" : "false");
    const console::ParseResult again = console::parse_client_message(buf);
    NUDGE_FUZZ_CHECK(again.message.has_value(), "re-serialised input rejected");
    const auto& in2 = std::get<console::InputMsg>(*again.message);
    NUDGE_FUZZ_CHECK(in2.seq == in->seq && in2.axes == in->axes && in2.clutch == in->clutch &&
                         in2.gripper_close == in->gripper_close,
                     "input does not round-trip");
  } else if (const auto* sb = std::get_if<console::StudyBeginMsg>(&m)) {
    NUDGE_FUZZ_CHECK(console::valid_subject_id(sb->subject) && !sb->subject.empty() &&
                         sb->subject.size() <= console::kMaxSubjectIdChars,
                     "invalid subject id accepted");
    for (char c : sb->subject)
      NUDGE_FUZZ_CHECK((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-',
                       "subject id character");
  } else if (const auto* lk = std::get_if<console::LikertMsg>(&m)) {
    NUDGE_FUZZ_CHECK(lk->value >= -4 && lk->value <= 4, "likert value out of range");
    NUDGE_FUZZ_CHECK(known_condition(lk->condition), "unknown likert condition");
    // The value field must be an integer literal in -4..4: find it in the text and check
    // the accepted value equals what the sender wrote (no wrap-around of big integers).
    const auto pos = text.find("\"value\"");
    if (pos != std::string::npos && text.find("\"value\"", pos + 1) == std::string::npos) {
      std::size_t k = text.find(':', pos) + 1;
      while (k < text.size() && (text[k] == ' ' || text[k] == '\t' || text[k] == '\n' || text[k] == '\r')) ++k;
      std::size_t e = k;
      if (e < text.size() && text[e] == '-') ++e;
      while (e < text.size() && text[e] >= '0' && text[e] <= '9') ++e;
      const std::string lit = text.substr(k, e - k);
      NUDGE_FUZZ_CHECK(lit.size() <= 3, "accepted a Likert value written with more digits than -4..4 has");
    }
  } else if (const auto* pf = std::get_if<console::PreferenceMsg>(&m)) {
    NUDGE_FUZZ_CHECK(known_condition(pf->condition), "unknown preference condition");
  } else if (const auto* pg = std::get_if<console::PingMsg>(&m)) {
    NUDGE_FUZZ_CHECK(std::isfinite(pg->client_time_ms), "ping time not finite");
  }
  return 0;
}

NUDGE_FUZZ_ENTRY(console_protocol)
