#include <gtest/gtest.h>

#include <map>
#include <set>

#include "nudge/study/protocol.hpp"
#include "nudge/study/ratings.hpp"

using namespace nudge;
using namespace nudge::study;

TEST(Protocol, BalancedLatinSquareIsCounterbalanced) {
  // Every condition once in every position, and every ordered pair (a then b) exactly once.
  std::map<std::pair<int, int>, int> follows;
  for (int r = 0; r < 4; ++r) {
    const auto row = balanced_latin_row(r);
    EXPECT_EQ(std::set<int>(row.begin(), row.end()).size(), 4u);
    for (int i = 0; i + 1 < 4; ++i) ++follows[{row[i], row[i + 1]}];
  }
  for (int pos = 0; pos < 4; ++pos) {
    std::set<int> at;
    for (int r = 0; r < 4; ++r) at.insert(balanced_latin_row(r)[pos]);
    EXPECT_EQ(at.size(), 4u) << "position " << pos;
  }
  EXPECT_EQ(follows.size(), 12u);
  for (const auto& [pair, n] : follows) EXPECT_EQ(n, 1);
}

TEST(Protocol, SubjectsBlocksSeedsAndJsonRoundTrip) {
  const Protocol p = make_protocol(8, 2, 42);
  ASSERT_EQ(p.subjects.size(), 8u);
  std::set<std::uint64_t> seeds;
  for (int g = 0; g < 2; ++g) {
    std::set<std::vector<int>> rows;
    for (int s = 4 * g; s < 4 * g + 4; ++s) {
      std::vector<int> order;
      for (const auto& c : p.subjects[s].block_order) order.push_back(c.involvement == control::Involvement::kShared
                                                                          ? (c.coupling == control::CouplingMode::kPositionVelocity ? 0 : 1)
                                                                          : (c.coupling == control::CouplingMode::kPositionVelocity ? 2 : 3));
      rows.insert(order);
    }
    EXPECT_EQ(rows.size(), 4u) << "each group of 4 subjects uses the 4 Latin-square rows";
  }
  for (const auto& s : p.subjects) {
    ASSERT_EQ(s.trials.size(), 8u);
    for (int i = 0; i < 8; ++i) {
      EXPECT_EQ(s.trials[i].condition, s.block_order[i / 2]);  // blocks of 2 repetitions
      EXPECT_EQ(s.trials[i].repetition, i % 2 + 1);
      seeds.insert(s.trials[i].trial_seed);
    }
    seeds.insert(s.subject_seed);
  }
  EXPECT_EQ(seeds.size(), 8u * 9u);  // all distinct
  const Protocol q = protocol_from_json(to_json(p));
  EXPECT_EQ(to_json(q), to_json(p));
  EXPECT_EQ(to_json(make_protocol(8, 2, 42)), to_json(p));      // deterministic
  EXPECT_NE(to_json(make_protocol(8, 2, 43)), to_json(p));
  EXPECT_THROW(make_protocol(0, 2, 1), std::invalid_argument);
  EXPECT_THROW(make_protocol(3, 0, 1), std::invalid_argument);
}

TEST(Ratings, FasterAndEasierConditionsRateHigher) {
  RatingModel m;
  m.bias_sd = 0.0;
  m.noise_sd = 0.0;
  std::array<ConditionExperience, 4> exp{};
  const double times[4] = {10, 12, 18, 25}, effort[4] = {10, 12, 20, 30};
  for (int i = 0; i < 4; ++i) exp[i] = {std::log(times[i]), effort[i], 2};
  const Answers a = answer_questionnaire(m, exp, 1);
  for (int i = 0; i + 1 < 4; ++i) EXPECT_GE(a.ratings[i], a.ratings[i + 1]);
  EXPECT_GT(a.ratings[0], a.ratings[3]);
  EXPECT_EQ(a.preferred, 0);
  for (int r : a.ratings) {
    EXPECT_GE(r, 1);
    EXPECT_LE(r, 9);
  }
  // Identical experiences: all ratings equal (no built-in preference for any condition).
  for (auto& e : exp) e = {std::log(15.0), 15.0, 2};
  const Answers b = answer_questionnaire(m, exp, 1);
  for (int r : b.ratings) EXPECT_EQ(r, b.ratings[0]);
}
