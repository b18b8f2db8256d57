#pragma once
// Helpers shared by the stats tests: fixture paths and R-vs-nudge JSON comparison.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

namespace nudge::stats::testing {

inline std::filesystem::path fixtures() {
  return std::filesystem::path(NUDGE_SOURCE_DIR) / "tests" / "fixtures" / "stats";
}

inline nlohmann::json load_json(const std::filesystem::path& p) {
  std::ifstream in(p);
  if (!in) throw std::runtime_error("cannot open " + p.string());
  return nlohmann::json::parse(in);
}

// 1e-6 relative for every non-zero value, however small (p-values of 1e-60 included); only
// an exact zero in R compares with an absolute 1e-12.
inline bool close(double expected, double actual) {
  const double diff = std::fabs(expected - actual);
  if (expected == 0.0) return diff <= 1e-12;
  return diff <= 1e-6 * std::fabs(expected);
}

// Every leaf of `expected` (R) must be present in `actual` (nudge) and agree. Returns the
// number of numbers (and nulls) compared; failures are reported with their JSON path. The
// largest relative deviation seen (non-zero R values) goes to *max_rel when given.
inline int compare_json(const nlohmann::json& expected, const nlohmann::json& actual,
                        const std::string& path, double* max_rel = nullptr) {
  int count = 0;
  if (expected.is_object()) {
    for (auto it = expected.begin(); it != expected.end(); ++it) {
      if (!actual.is_object() || !actual.contains(it.key())) {
        ADD_FAILURE() << path << "/" << it.key() << " missing in nudge's output";
        continue;
      }
      count += compare_json(it.value(), actual.at(it.key()), path + "/" + it.key(), max_rel);
    }
  } else if (expected.is_array()) {
    if (!actual.is_array() || actual.size() != expected.size()) {
      ADD_FAILURE() << path << ": array size differs";
      return count;
    }
    for (size_t i = 0; i < expected.size(); ++i)
      count += compare_json(expected[i], actual[i], path + "/" + std::to_string(i), max_rel);
  } else if (expected.is_number()) {
    if (!actual.is_number()) {
      ADD_FAILURE() << path << ": R has " << expected << ", nudge has " << actual;
      return count;
    }
    const double e = expected.get<double>(), a = actual.get<double>();
    if (max_rel && e != 0.0) *max_rel = std::max(*max_rel, std::fabs(a - e) / std::fabs(e));
    EXPECT_TRUE(close(e, a)) << path << ": R " << std::setprecision(15) << e << " vs nudge " << a
                             << " (rel " << std::fabs(a - e) / std::fabs(e) << ")";
    ++count;
  } else {
    EXPECT_EQ(expected, actual) << path;
    if (expected.is_null()) ++count;  // R's NA: nudge must say null too
  }
  return count;
}

}  // namespace nudge::stats::testing
