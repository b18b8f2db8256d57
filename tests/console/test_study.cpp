#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "nudge/console/study.hpp"
#include "nudge/console/trial_meter.hpp"
#include "nudge/control/condition.hpp"
#include "nudge/study/folder.hpp"

using namespace nudge;
using namespace nudge::console;
namespace fs = std::filesystem;

namespace {
fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("nudge_console_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}
std::vector<std::string> lines(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}
}  // namespace

TEST(StudyOrder, BalancedLatinSquareEveryFourSubjects) {
  for (std::uint64_t seed : {1ull, 2018ull, 99991ull}) {
    for (int block = 0; block < 3; ++block) {
      std::map<std::pair<int, std::string>, int> at_position;
      std::map<std::pair<std::string, std::string>, int> follows;
      std::set<std::string> rows;
      for (int s = 4 * block; s < 4 * block + 4; ++s) {
        const auto o = counterbalanced_order(seed, s);
        EXPECT_EQ(std::set<std::string>(o.begin(), o.end()).size(), 4u) << "a permutation";
        std::string key;
        for (int p = 0; p < 4; ++p) {
          ++at_position[{p, o[static_cast<std::size_t>(p)]}];
          key += o[static_cast<std::size_t>(p)];
          if (p) ++follows[{o[static_cast<std::size_t>(p - 1)], o[static_cast<std::size_t>(p)]}];
        }
        rows.insert(key);
      }
      EXPECT_EQ(rows.size(), 4u);
      EXPECT_EQ(at_position.size(), 16u);  // each condition once in each position
      for (auto& [k, n] : at_position) EXPECT_EQ(n, 1);
      EXPECT_EQ(follows.size(), 12u);      // each ordered pair of neighbours exactly once
      for (auto& [k, n] : follows) EXPECT_EQ(n, 1);
    }
  }
  // Each group of four draws its own order of the rows: some group differs from the first.
  bool groups_differ = false;
  for (int g = 1; g < 6; ++g)
    groups_differ = groups_differ || counterbalanced_order(7, 4 * g) != counterbalanced_order(7, 0);
  EXPECT_TRUE(groups_differ);
  bool differs = false;  // the seed randomises the design
  for (int s = 0; s < 4; ++s) differs = differs || counterbalanced_order(1, s) != counterbalanced_order(2, s);
  EXPECT_TRUE(differs);
}

TEST(StudySession, FullProtocolWritesTheStudyFolder) {
  const fs::path dir = fresh_dir("full");
  std::array<std::string, 4> first_order;
  {
    StudySession st({dir, 42, 2});
    EXPECT_EQ(st.phase(), StudyPhase::kNone);
    EXPECT_NE(st.start_trial(), "");  // nothing before begin
    EXPECT_NE(st.begin("bad id"), "");
    ASSERT_EQ(st.begin("P01"), "");
    EXPECT_EQ(st.order(), counterbalanced_order(42, 0));
    EXPECT_NE(st.answer_likert(st.current_condition(), 1), "");  // not yet
    int trial = 0;
    for (int c = 0; c < 4; ++c) {
      ASSERT_EQ(st.phase(), StudyPhase::kReady);
      EXPECT_EQ(st.current_condition(), st.order()[static_cast<std::size_t>(c)]);
      ASSERT_EQ(st.start_training(), "");
      EXPECT_NE(st.start_trial(), "");  // not during training
      ASSERT_EQ(st.stop_training(), "");
      if (c == 0) {  // an aborted trial is redone, not recorded
        ASSERT_EQ(st.start_trial(), "");
        ASSERT_EQ(st.abort_trial("x.csv"), "");
        EXPECT_EQ(st.repetition(), 1);
      }
      for (int r = 1; r <= 2; ++r) {
        EXPECT_EQ(st.repetition(), r);
        ASSERT_EQ(st.start_trial(), "");
        ++trial;
        ASSERT_EQ(st.finish_trial({10.0 + trial, 0.5 + 0.01 * trial, 1.0 + 0.1 * trial}, "log.csv"), "");
      }
      ASSERT_EQ(st.phase(), StudyPhase::kLikert);
      EXPECT_NE(st.answer_likert(st.current_condition(), 7), "");
      const std::string other = st.order()[static_cast<std::size_t>((c + 1) % 4)];
      EXPECT_NE(st.answer_likert(other, 1), "");
      ASSERT_EQ(st.answer_likert(st.current_condition(), c - 2), "");
    }
    ASSERT_EQ(st.phase(), StudyPhase::kPreference);
    EXPECT_NE(st.answer_preference("Z+ZZ"), "");
    ASSERT_EQ(st.answer_preference("S+VV"), "");
    EXPECT_EQ(st.phase(), StudyPhase::kDone);

    const auto trials = lines(dir / "trials.csv");
    ASSERT_EQ(trials.size(), 9u);
    EXPECT_EQ(trials[0].rfind("subject,condition,repetition,time,length,angle", 0), 0u);
    std::map<std::string, int> per_condition;
    for (std::size_t i = 1; i < trials.size(); ++i) {
      std::stringstream ss(trials[i]);
      std::string subj, cond, rep, time;
      std::getline(ss, subj, ',');
      std::getline(ss, cond, ',');
      std::getline(ss, rep, ',');
      std::getline(ss, time, ',');
      EXPECT_EQ(subj, "P01");
      EXPECT_EQ(cond, st.order()[(i - 1) / 2]);
      EXPECT_EQ(rep, std::to_string((i - 1) % 2 + 1));
      EXPECT_NEAR(std::stod(time), 10.0 + static_cast<double>(i), 1e-9);
      ++per_condition[cond];
    }
    EXPECT_EQ(per_condition.size(), 4u);
    const auto likert = lines(dir / "likert.csv");
    ASSERT_EQ(likert.size(), 5u);
    EXPECT_EQ(likert[0], "subject,condition,likert");
    EXPECT_EQ(likert[1], "P01," + st.order()[0] + ",3");  // -2 on the bipolar scale, stored 1..9
    EXPECT_EQ(likert[4], "P01," + st.order()[3] + ",6");
    const auto pref = lines(dir / "preferences.csv");
    ASSERT_EQ(pref.size(), 2u);
    EXPECT_EQ(pref[0], "subject,preferred");
    EXPECT_EQ(pref[1], "P01,S+VV");
    EXPECT_TRUE(fs::is_directory(dir / "logs"));
    first_order = st.order();
    // While this session holds the folder, another one is refused (one writer at a time).
    EXPECT_THROW(StudySession({dir, 42, 2}), std::runtime_error);
  }

  // A second session on the same folder continues the design with the next row.
  StudySession again({dir, 1, 3});
  EXPECT_EQ(again.seed(), 42u);  // protocol.json wins
  EXPECT_EQ(again.repetitions(), 2);
  EXPECT_NE(again.begin("P01"), "");  // P01 finished: nothing to resume
  EXPECT_EQ(first_order, counterbalanced_order(42, 0));
  ASSERT_EQ(again.begin("P02"), "");
  EXPECT_EQ(again.order(), counterbalanced_order(42, 1));
  std::ifstream in(dir / "protocol.json");
  const auto j = nlohmann::json::parse(in);
  ASSERT_EQ(j.at("subjects").size(), 2u);
  EXPECT_EQ(j.at("subjects")[1].at("id"), "P02");
  fs::remove_all(dir);
}

TEST(StudyOrder, IsTheVirtualStudysBlockOrder) {
  // One counterbalancing function: the console's orders are study::block_order's.
  for (std::uint64_t seed : {1ull, 42ull})
    for (int s = 0; s < 9; ++s) {
      const auto names = counterbalanced_order(seed, s);
      const auto idx = study::block_order(seed, s);
      for (std::size_t p = 0; p < 4; ++p)
        EXPECT_EQ(names[p], control::to_string(control::kPaperConditions[static_cast<std::size_t>(idx[p])]));
    }
}

TEST(StudySession, ASubjectInterruptedMidSessionIsResumedWithItsTrialsKept) {
  const fs::path dir = fresh_dir("resume");
  std::array<std::string, 4> order;
  {
    StudySession st({dir, 7, 2});
    ASSERT_EQ(st.begin("P01"), "");
    order = st.order();
    for (int r = 1; r <= 2; ++r) {  // condition 1: both trials and its rating
      ASSERT_EQ(st.start_trial(), "");
      ASSERT_EQ(st.finish_trial({10.0 + r, 0.5, 1.0}, "a.csv"), "");
    }
    ASSERT_EQ(st.answer_likert(order[0], 2), "");
    ASSERT_EQ(st.start_trial(), "");  // condition 2: one trial recorded ...
    ASSERT_EQ(st.finish_trial({20.0, 0.5, 1.0}, "b.csv"), "");
    ASSERT_EQ(st.start_trial(), "");  // ... and the console dies in the next one
  }
  StudySession again({dir, 7, 2});
  ASSERT_EQ(again.begin("P01"), "");
  EXPECT_TRUE(again.resumed());
  EXPECT_EQ(again.phase(), StudyPhase::kReady);
  EXPECT_EQ(again.order(), order);
  EXPECT_EQ(again.current_condition(), order[1]);
  EXPECT_EQ(again.repetition(), 2);  // the interrupted trial is redone
  EXPECT_NE(again.message().find("resumed"), std::string::npos);
  ASSERT_EQ(again.start_trial(), "");
  ASSERT_EQ(again.finish_trial({21.0, 0.5, 1.0}, "c.csv"), "");
  EXPECT_EQ(again.phase(), StudyPhase::kLikert);
  // Nothing recorded before the crash was lost or repeated.
  const auto trials = lines(dir / "trials.csv");
  ASSERT_EQ(trials.size(), 5u);
  EXPECT_EQ(trials[3].rfind("P01," + order[1] + ",1,20.0000", 0), 0u);
  EXPECT_EQ(trials[4].rfind("P01," + order[1] + ",2,21.0000", 0), 0u);
  std::ifstream in(dir / "protocol.json");
  EXPECT_EQ(nlohmann::json::parse(in).at("subjects").size(), 1u);  // still one subject
  fs::remove_all(dir);
}

TEST(StudySession, RejectsCorruptProtocol) {
  const fs::path dir = fresh_dir("corrupt");
  fs::create_directories(dir);
  std::ofstream(dir / "protocol.json") << "{ not json";
  EXPECT_THROW(StudySession({dir, 1, 2}), std::runtime_error);
  fs::remove_all(dir);
}

TEST(TrialMeter, ClosedFormPathAndRotation) {
  // Straight line of 0.3 m while turning 1.2 rad about a fixed axis, 1 kHz for 2 s,
  // after 0.5 s at rest (not counted).
  TrialMeter m;
  const Vec3 axis = Vec3(1, 2, 2).normalized();
  for (int i = 0; i < 500; ++i) m.add(i * 1e-3, Pose::Identity(), false);
  EXPECT_FALSE(m.started());
  for (int i = 0; i <= 2000; ++i) {
    const double s = i / 2000.0;
    Pose p = Pose::Identity();
    p.translation() = Vec3(0.3 * s, 0, 0);
    p.linear() = Eigen::AngleAxisd(1.2 * s, axis).toRotationMatrix();
    m.add(0.5 + i * 1e-3, p, true);
  }
  m.finish(2.5);
  const auto r = m.result();
  // The clock starts at the first tick the TCP is seen moving (i = 1); the first 1/2000 of
  // the path is the step that revealed the motion.
  EXPECT_NEAR(r.time_s, 2.0 - 1e-3, 1e-9);
  EXPECT_NEAR(r.length_m, 0.3 * 1999.0 / 2000.0, 1e-9);
  EXPECT_NEAR(r.angle_rad, 1.2 * 1999.0 / 2000.0, 1e-9);
  // Back and forth counts twice (path length, not displacement).
  TrialMeter b;
  Pose p = Pose::Identity();
  b.add(0, p, true);
  p.translation() = Vec3(0, 0.01, 0);
  b.add(1, p, true);  // first motion
  p.translation() = Vec3(0, 0.11, 0);
  b.add(2, p, true);
  p.translation() = Vec3(0, 0.01, 0);
  b.add(3, p, true);
  EXPECT_NEAR(b.result().length_m, 0.2, 1e-12);
  // Commanded but not moving (e.g. pushing against a limit) does not start the clock.
  TrialMeter c;
  for (int i = 0; i < 10; ++i) c.add(i * 1e-3, Pose::Identity(), true);
  EXPECT_FALSE(c.started());
}
