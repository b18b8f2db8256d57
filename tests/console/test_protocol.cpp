#include <gtest/gtest.h>

#include <string>

#include "nudge/console/protocol.hpp"

using namespace nudge::console;

namespace {
RejectReason reject(const std::string& text) {
  const auto r = parse_client_message(text);
  EXPECT_FALSE(r.message.has_value()) << text;
  return r.reason;
}
}  // namespace

TEST(Protocol, ParsesInput) {
  const auto r = parse_client_message(R"({"type":"input","seq":7,"axes":[1,-1,0.5,0,0,-0.25],"clutch":true,"gripper":false})");
  ASSERT_TRUE(r.message) << r.detail;
  const auto& m = std::get<InputMsg>(*r.message);
  EXPECT_EQ(m.seq, 7u);
  EXPECT_DOUBLE_EQ(m.axes[0], 1.0);
  EXPECT_DOUBLE_EQ(m.axes[1], -1.0);
  EXPECT_DOUBLE_EQ(m.axes[5], -0.25);
  EXPECT_TRUE(m.clutch);
  EXPECT_FALSE(m.gripper_close);
}

TEST(Protocol, ParsesStudyMessages) {
  auto r = parse_client_message(R"({"type":"study_begin","subject":"S-01_a"})");
  ASSERT_TRUE(r.message);
  EXPECT_EQ(std::get<StudyBeginMsg>(*r.message).subject, "S-01_a");
  r = parse_client_message(R"({"type":"likert","condition":"S+VV","value":-4})");
  ASSERT_TRUE(r.message);
  EXPECT_EQ(std::get<LikertMsg>(*r.message).value, -4);
  EXPECT_EQ(std::get<LikertMsg>(*r.message).condition, "S+VV");
  r = parse_client_message(R"({"type":"preference","condition":"T+PV"})");
  ASSERT_TRUE(r.message);
  EXPECT_EQ(std::get<PreferenceMsg>(*r.message).condition, "T+PV");
  for (const char* t : {"request_control", "release_control", "trial_start", "trial_stop", "reset_robot"})
    EXPECT_TRUE(parse_client_message(std::string(R"({"type":")") + t + "\"}").message) << t;
  r = parse_client_message(R"({"type":"acknowledge"})");
  ASSERT_TRUE(r.message);
  EXPECT_TRUE(std::holds_alternative<AcknowledgeMsg>(*r.message));
  EXPECT_FALSE(parse_client_message(R"({"type":"acknowledge","force":true})").message);  // no extra keys
  r = parse_client_message(R"({"type":"training","start":false})");
  ASSERT_TRUE(r.message);
  EXPECT_FALSE(std::get<TrainingMsg>(*r.message).start);
}

TEST(Protocol, RejectsMalformed) {
  EXPECT_EQ(reject("{"), RejectReason::kBadJson);
  EXPECT_EQ(reject(""), RejectReason::kBadJson);
  EXPECT_EQ(reject("{\"type\":\"input\"} trailing"), RejectReason::kBadJson);
  EXPECT_EQ(reject("[1,2,3]"), RejectReason::kNotObject);
  EXPECT_EQ(reject("42"), RejectReason::kNotObject);
  EXPECT_EQ(reject(R"({"type":"launch_missiles"})"), RejectReason::kUnknownType);
  EXPECT_EQ(reject(R"({"kind":"input"})"), RejectReason::kBadField);
  EXPECT_EQ(reject(R"({"type":5})"), RejectReason::kBadField);
  EXPECT_EQ(reject(R"({"type":"input","seq":1,"axes":[0,0,0,0,0]})"), RejectReason::kBadField);
  EXPECT_EQ(reject(R"({"type":"input","seq":1,"axes":[0,0,0,0,0,0,0]})"), RejectReason::kBadField);
  EXPECT_EQ(reject(R"({"type":"input","seq":1,"axes":[0,0,"0",0,0,0]})"), RejectReason::kBadField);
  EXPECT_EQ(reject(R"({"type":"input","seq":1,"axes":[0,0,0,0,0,0],"clutch":1})"), RejectReason::kBadField);
  EXPECT_EQ(reject(R"({"type":"input","seq":1,"axes":[0,0,0,0,0,0],"extra":1})"), RejectReason::kBadField);
  EXPECT_EQ(reject(R"({"type":"trial_start","now":true})"), RejectReason::kBadField);
  EXPECT_EQ(reject(R"({"type":"likert","condition":"S+VV","value":2.5})"), RejectReason::kBadField);
  EXPECT_EQ(reject(R"({"type":"study_begin","subject":7})"), RejectReason::kBadField);
}

TEST(Protocol, RejectsOutOfRangeAndNonFinite) {
  EXPECT_EQ(reject(R"({"type":"input","seq":1,"axes":[1.0001,0,0,0,0,0]})"), RejectReason::kOutOfRange);
  EXPECT_EQ(reject(R"({"type":"input","seq":-1,"axes":[0,0,0,0,0,0]})"), RejectReason::kOutOfRange);
  // JSON has no NaN/Inf literals; an overflowing exponent is the way they sneak in.
  const auto overflow = parse_client_message(R"({"type":"input","seq":1,"axes":[1e999,0,0,0,0,0]})");
  ASSERT_FALSE(overflow.message);
  EXPECT_TRUE(overflow.reason == RejectReason::kNonFinite || overflow.reason == RejectReason::kBadJson)
      << to_string(overflow.reason);
  EXPECT_EQ(reject(R"({"type":"input","seq":1,"axes":[NaN,0,0,0,0,0]})"), RejectReason::kBadJson);
  EXPECT_EQ(reject(R"({"type":"likert","condition":"S+VV","value":5})"), RejectReason::kOutOfRange);
  EXPECT_EQ(reject(R"({"type":"likert","condition":"X+YY","value":1})"), RejectReason::kOutOfRange);
  EXPECT_EQ(reject(R"({"type":"study_begin","subject":""})"), RejectReason::kOutOfRange);
  EXPECT_EQ(reject(R"({"type":"study_begin","subject":"a/../b"})"), RejectReason::kOutOfRange);
  EXPECT_EQ(reject(R"({"type":"study_begin","subject":"a,b"})"), RejectReason::kOutOfRange);
  EXPECT_EQ(reject(R"({"type":"study_begin","subject":")" + std::string(33, 'x') + "\"}"),
            RejectReason::kOutOfRange);
}

TEST(Protocol, RejectsOversizedBeforeParsing) {
  std::string big = R"({"type":"ping","t":1,"pad":")" + std::string(kMaxClientMessageBytes, 'x') + "\"}";
  EXPECT_EQ(reject(big), RejectReason::kOversized);
  // Deep nesting within the size limit is rejected without exhausting the stack.
  std::string deep(kMaxClientMessageBytes / 2, '[');
  deep += std::string(kMaxClientMessageBytes / 2, ']');
  EXPECT_EQ(reject(deep), RejectReason::kNotObject);
}

TEST(Protocol, DropCountersCountByReason) {
  DropCounters c;
  for (const char* t : {"{", "[]", R"({"type":"x"})", R"({"type":"x"})"}) {
    const auto r = parse_client_message(t);
    ASSERT_FALSE(r.message);
    c.count(r.reason);
  }
  EXPECT_EQ(c.get(RejectReason::kBadJson), 1u);
  EXPECT_EQ(c.get(RejectReason::kNotObject), 1u);
  EXPECT_EQ(c.get(RejectReason::kUnknownType), 2u);
  EXPECT_EQ(c.total(), 4u);
}

TEST(Protocol, DuplicateKeysAreRefusedAtAnyDepth) {
  for (const char* text : {R"({"type":"ping","t":1,"t":2})", R"({"type":"ping","type":"ping","t":1})",
                           R"({"type":"input","seq":1,"axes":[0,0,0,0,0,0],"clutch":false,"clutch":true})"}) {
    SCOPED_TRACE(text);
    const ParseResult r = parse_client_message(text);
    EXPECT_FALSE(r.message.has_value());
    EXPECT_EQ(r.reason, RejectReason::kDuplicateKey);
  }
  // The same key in different objects is fine (and an unknown nested object is still refused
  // for its own reason).
  EXPECT_EQ(parse_client_message(R"({"type":"ping","t":1,"x":{"t":1}})").reason, RejectReason::kBadField);
  EXPECT_EQ(to_string(RejectReason::kDuplicateKey), "duplicate_key");
}

TEST(Protocol, ParsesStopResumeAndTakeControl) {
  EXPECT_TRUE(std::holds_alternative<StopMsg>(*parse_client_message(R"({"type":"stop"})").message));
  EXPECT_TRUE(std::holds_alternative<ResumeMsg>(*parse_client_message(R"({"type":"resume"})").message));
  EXPECT_TRUE(std::holds_alternative<TakeControlMsg>(*parse_client_message(R"({"type":"take_control"})").message));
  EXPECT_FALSE(parse_client_message(R"({"type":"stop","who":1})").message);
}
