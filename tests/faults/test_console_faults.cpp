// Hostile WebSocket messages that must never reach the study data.
#include <gtest/gtest.h>

#ifdef NUDGE_FAULTS_HAVE_CONSOLE
#include <variant>

#include "nudge/console/protocol.hpp"

using namespace nudge::console;

// docs/console.md: `likert` carries an integer value −4..4. An unsigned JSON integer above
// INT64_MAX (nlohmann stores it as number_unsigned) must be rejected as out of range, not
// wrapped around to a small negative rating by get<std::int64_t>() (src/console/protocol.cpp,
// the `likert` branch of parse_object).
TEST(ConsoleFaults, HugeUnsignedLikertValueIsRejected) {
  for (const char* text : {R"({"type":"likert","condition":"S+PV","value":18446744073709551613})",
                           R"({"type":"likert","condition":"S+PV","value":18446744073709551612})",
                           R"({"type":"likert","condition":"S+PV","value":9223372036854775808})"}) {
    SCOPED_TRACE(text);
    const ParseResult r = parse_client_message(text);
    ASSERT_FALSE(r.message.has_value()) << "accepted as value "
                                        << std::get<LikertMsg>(*r.message).value;
    EXPECT_EQ(r.reason, RejectReason::kOutOfRange);
  }
}

// Sanity of the same path: in-range values are accepted, others rejected.
TEST(ConsoleFaults, LikertRange) {
  EXPECT_TRUE(parse_client_message(R"({"type":"likert","condition":"S+PV","value":-4})").message);
  EXPECT_TRUE(parse_client_message(R"({"type":"likert","condition":"T+VV","value":4})").message);
  EXPECT_FALSE(parse_client_message(R"({"type":"likert","condition":"T+VV","value":5})").message);
  EXPECT_FALSE(parse_client_message(R"({"type":"likert","condition":"T+VV","value":-9223372036854775808})").message);
  EXPECT_FALSE(parse_client_message(R"({"type":"input","seq":1,"axes":[1e999,0,0,0,0,0]})").message);
}
#endif

// YAML configuration: a mapping whose key is not a scalar (`{}: 1`, `[a, b]: 1`) must be
// rejected with config::ConfigError naming the place, like every other bad key. Found by
// fuzz_control_settings / fuzz_trial_config (fuzz/regressions/*/nonscalar_key.yaml):
// src/config/reader.cpp, Reader::finish(), `kv.first.as<std::string>()` throws
// YAML::TypedBadConversion, which escapes parse_trial_config / read_control_settings (and
// terminates `nudge trial --config` with an uncaught exception).
#include "nudge/config/reader.hpp"
#include "nudge/sim/trial.hpp"

TEST(ConfigFaults, NonScalarKeyIsAConfigError) {
  for (const char* text : {"{}: 1\n", "[a, b]: 1\n", "control: {{}: 1}\n"}) {
    SCOPED_TRACE(text);
    EXPECT_THROW(nudge::sim::parse_trial_config(text), nudge::config::ConfigError);
  }
  nudge::config::Reader r = nudge::config::Reader::from_string("{}:\n");
  EXPECT_THROW(r.finish(), nudge::config::ConfigError);
}
