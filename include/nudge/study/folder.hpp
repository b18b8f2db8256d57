#pragma once
// A study folder on disk: the one writer of protocol.json and the study's tables, for the
// virtual study (study::run_study) and the study with people (console::StudySession), so
// that `nudge analyze DIR` reads either.
//
//   - One writer at a time: the object holds an exclusive lock on DIR/.nudge-study.lock
//     (flock(2), released when the process ends, however it ends) for its lifetime; a second
//     writer gets a clear error naming the holder's pid.
//   - Every file is replaced atomically (written to a temporary file, fsync'ed, renamed
//     over the old one, directory fsync'ed): a crash leaves the old or the new file, never
//     a torn one.
//   - Tables (CSV) are appended a row at a time by rewriting them atomically, and checked
//     against their header.
//
// Counterbalancing: block_order() is the one balanced Latin square of the project.
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace nudge::study {

class StudyFolder {
 public:
  // Creates `dir` (and parents) if needed and takes its lock. Throws std::runtime_error when
  // the folder cannot be created or another writer holds it.
  explicit StudyFolder(std::filesystem::path dir);
  ~StudyFolder();
  StudyFolder(const StudyFolder&) = delete;
  StudyFolder& operator=(const StudyFolder&) = delete;

  const std::filesystem::path& dir() const noexcept { return dir_; }
  std::filesystem::path path(const std::string& name) const { return dir_ / name; }

  bool has_protocol() const;
  // Throws std::runtime_error naming the file when it is not a JSON object.
  nlohmann::json read_protocol() const;
  void write_protocol(const nlohmann::json& protocol) const;

  // Atomic replacement of DIR/name (name may contain a subfolder that exists).
  void write_file(const std::string& name, const std::string& content) const;

  // The rows (without the header line) of table DIR/name; empty when the file does not
  // exist. Throws std::runtime_error when its first line is not `header`.
  std::vector<std::string> read_rows(const std::string& name, const std::string& header) const;
  // Appends one row (no newline) under `header`, creating the table if needed.
  void append_row(const std::string& name, const std::string& header, const std::string& row) const;

  // Removes what a study writes here (the files and subfolders named in `names`), never
  // anything else. For --overwrite.
  void remove(const std::vector<std::string>& names) const;

 private:
  std::filesystem::path dir_;
  int lock_fd_ = -1;
};

// The block order (indices into control::kPaperConditions) of the subject at 0-based
// position `subject_index` in a study with `seed`: a balanced Latin square (Williams design:
// every condition in every position, and after every other condition, once per 4 subjects),
// each group of 4 consecutive subjects taking the 4 rows in an order drawn from the seed.
// Portable: the draws are SplitMix64 and an explicit Fisher-Yates, so the same seed gives
// the same orders with any compiler and standard library.
std::array<int, 4> block_order(std::uint64_t seed, int subject_index);

// Shuffles v in place (Fisher-Yates) with unbiased index draws from SplitMix64 seeded by
// `seed`: the same permutation with any compiler and standard library (std::shuffle's use of
// the engine is unspecified).
void seeded_shuffle(std::vector<int>& v, std::uint64_t seed);

// The balanced Latin square row `row` over n (even) conditions: first row 0, 1, n−1, 2,
// n−2, ...; row r adds r (mod n).
std::vector<int> balanced_latin_row(int row, int n = 4);

// SplitMix64 finaliser: decorrelates seeds derived from one study seed.
std::uint64_t mix_seed(std::uint64_t x) noexcept;

}  // namespace nudge::study
