#pragma once
// Reading selected numeric columns of a sweep's studies.csv, streamed (module-private).
#include <filesystem>
#include <string>
#include <vector>

namespace nudge::sweep::detail {

struct StudiesTable {
  std::vector<std::string> names;          // the wanted columns, in the order asked
  std::vector<int> point;                  // per study
  std::vector<std::vector<double>> cols;   // cols[c][study]; NaN for an empty cell
};

// Throws std::runtime_error on a missing file, a missing column or a malformed row.
StudiesTable read_studies(const std::filesystem::path& csv, const std::vector<std::string>& wanted);

}  // namespace nudge::sweep::detail
