// No setting lacks an upper bound: every number any reader takes from a configuration
// (control, scene, operator, master, trial; runtime) has a finite, physical range, and a value
// of 1e9 (or 2e9 for an integer) for it is refused with an error that names the key and the
// range. The keys are not listed here: they are recorded while configs/default.yaml (which
// writes every key out, DefaultYaml.WritesEveryAcceptedKeyOut) is read, so a key added later
// is covered by this test without touching it.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <map>
#include <sstream>
#include <string>

#include "nudge/config/reader.hpp"
#include "nudge/sim/trial.hpp"
#ifdef NUDGE_TEST_HAVE_RUNTIME
#include "nudge/runtime/loop.hpp"
#endif

namespace {

using namespace nudge;
using ::testing::HasSubstr;

const std::string kDefaultYaml = std::string(NUDGE_SOURCE_DIR) + "/configs/default.yaml";

// The largest bound a physical setting of nudge may have: 1e9 (the values of issue 17:
// 1e9..1e308) must be refused everywhere.
constexpr double kSaneMax = 1e8;

std::map<std::string, config::NumericBoundRecorder::Entry> recorded_trial_keys() {
  config::NumericBoundRecorder rec;
  (void)sim::load_trial_config(kDefaultYaml);
  std::map<std::string, config::NumericBoundRecorder::Entry> out;
  for (const auto& e : rec.entries()) out.emplace(e.path, e);
  return out;
}

// "a.b.c" in the document -> that node.
YAML::Node at(YAML::Node root, const std::string& path) {
  std::stringstream ss(path);
  std::string part;
  YAML::Node n = root;
  while (std::getline(ss, part, '.')) n.reset(n[part]);
  return n;
}

// The upper bound as the reader's error writes it.
std::string bound_text(const config::NumericBoundRecorder::Entry& e) {
  if (e.integer) return std::to_string(static_cast<long long>(e.max)) + "]";
  std::ostringstream s;
  s << e.max << "]";
  return s.str();
}

std::string trial_error(const std::string& yaml) {
  try {
    sim::parse_trial_config(yaml, "cfg.yaml");
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(SettingBounds, EveryNumberOfTheTrialConfigurationHasAFinitePhysicalUpperBound) {
  const auto keys = recorded_trial_keys();
  ASSERT_GT(keys.size(), 80u) << "the recorder saw too few keys: is default.yaml read?";
  int checked = 0;
  for (const auto& [path, e] : keys) {
    SCOPED_TRACE(path);
    EXPECT_TRUE(std::isfinite(e.max)) << "no upper bound";
    EXPECT_LE(e.max, kSaneMax) << "an upper bound no physical setting needs";
    EXPECT_TRUE(std::isfinite(e.min));

    // The key set to a value above its bound, everything else at its default.
    YAML::Node doc = YAML::LoadFile(kDefaultYaml);
    YAML::Node n = at(doc, path);
    ASSERT_TRUE(n.IsDefined()) << "recorded key not in configs/default.yaml";
    const double big = e.integer ? 2e9 : 1e9;
    if (n.IsSequence()) {
      if (n.size() == 0) n.push_back(big);  // an empty default list (robot.home_deg: automatic)
      for (std::size_t i = 0; i < n.size(); ++i) n[i] = big;
    } else {
      n = e.integer ? YAML::Node(2000000000) : YAML::Node(big);
    }
    YAML::Emitter out;
    out << doc;
    const std::string err = trial_error(out.c_str());
    EXPECT_THAT(err, HasSubstr(path)) << "not refused, or the error does not name the key";
    EXPECT_THAT(err, HasSubstr(bound_text(e)))
        << "the error does not give the range";
    ++checked;
  }
  EXPECT_EQ(checked, static_cast<int>(keys.size()));
}

#ifdef NUDGE_TEST_HAVE_RUNTIME
TEST(SettingBounds, EveryNumberOfTheRuntimeSectionHasAFiniteUpperBound) {
  std::map<std::string, config::NumericBoundRecorder::Entry> keys;
  {
    config::NumericBoundRecorder rec;
    config::Reader root = config::Reader::from_string("runtime: {}\n");
    config::Reader s = root.section("runtime");
    (void)runtime::read_loop_config(s);
    for (const auto& e : rec.entries()) keys.emplace(e.path, e);
  }
  ASSERT_GT(keys.size(), 10u);
  for (const auto& [path, e] : keys) {
    SCOPED_TRACE(path);
    EXPECT_TRUE(std::isfinite(e.max));
    EXPECT_LE(e.max, kSaneMax);
    const std::string key = path.substr(path.find('.') + 1);
    const std::string yaml = "runtime: {" + key + ": " + (e.integer ? std::string("2000000000") : std::string("1e9")) + "}\n";
    try {
      config::Reader root = config::Reader::from_string(yaml, "cfg.yaml");
      config::Reader s = root.section("runtime");
      (void)runtime::read_loop_config(s);
      ADD_FAILURE() << "1e9 accepted";
    } catch (const config::ConfigError& err) {
      EXPECT_THAT(std::string(err.what()), HasSubstr(path));
      EXPECT_THAT(std::string(err.what()), HasSubstr(bound_text(e)));
    }
  }
}
#endif

// The inputs of issue 17 through the trial configuration.
TEST(SettingBounds, ForcesAndSpeedsOfTheIssueAreRefused) {
  EXPECT_THAT(trial_error("control: {coupling: {shared_pv: {max_force_N: 1e9}}}"),
              HasSubstr("control.coupling.shared_pv.max_force_N: value 1e+09 out of range (0, 1000]"));
  EXPECT_THAT(trial_error("control: {max_tool_speed_m_s: 1e308}"),
              HasSubstr("control.max_tool_speed_m_s: value 1e+308 out of range (0, 10]"));
  EXPECT_THAT(trial_error("scene: {gripper: {grip_force_N: 1e12}}"), HasSubstr("scene.gripper.grip_force_N"));
  EXPECT_THAT(trial_error("master: {wall_stiffness_N_per_m: .inf}"), HasSubstr("must be finite"));
  EXPECT_THAT(trial_error("trial: {time_limit_s: .nan}"), HasSubstr("trial.time_limit_s: must be finite"));
}

}  // namespace
