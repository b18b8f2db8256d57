#include "nudge/study/folder.hpp"

#include "nudge/util/atomic_file.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace nudge::study {

namespace fs = std::filesystem;

namespace {

constexpr const char* kLockName = ".nudge-study.lock";

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error(p.string() + ": cannot read");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The lines of a text file, with LF, CRLF or a lone CR as line ends.
std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::string cur;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n' || c == '\r') {
      lines.push_back(cur);
      cur.clear();
      if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) lines.push_back(cur);
  return lines;
}

}  // namespace

StudyFolder::StudyFolder(fs::path dir) : dir_(std::move(dir)) {
  if (dir_.empty()) throw std::runtime_error("study folder: no path given");
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec || !fs::is_directory(dir_))
    throw std::runtime_error(dir_.string() + ": cannot create the study folder" + (ec ? ": " + ec.message() : ""));
  const fs::path lock = dir_ / kLockName;
  lock_fd_ = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (lock_fd_ < 0) throw std::runtime_error(lock.string() + ": cannot open the lock file: " + std::strerror(errno));
  if (::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
    const int e = errno;
    std::string holder;
    char buf[32] = {};
    if (::pread(lock_fd_, buf, sizeof buf - 1, 0) > 0) holder = std::string(buf).substr(0, std::string(buf).find('\n'));
    ::close(lock_fd_);
    lock_fd_ = -1;
    if (e == EWOULDBLOCK)
      throw std::runtime_error(dir_.string() + ": another nudge process" +
                               (holder.empty() ? "" : " (pid " + holder + ")") +
                               " is writing this study folder; one writer at a time");
    throw std::runtime_error(lock.string() + ": cannot lock: " + std::strerror(e));
  }
  // Who holds it, for the error above (informative only: the lock is the flock).
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(lock_fd_, 0) == 0) (void)!::pwrite(lock_fd_, pid.data(), pid.size(), 0);
}

StudyFolder::~StudyFolder() {
  if (lock_fd_ >= 0) {
    (void)!::ftruncate(lock_fd_, 0);
    ::flock(lock_fd_, LOCK_UN);
    ::close(lock_fd_);
  }
}

bool StudyFolder::has_protocol() const { return fs::exists(dir_ / "protocol.json"); }

nlohmann::json StudyFolder::read_protocol() const {
  const fs::path p = dir_ / "protocol.json";
  nlohmann::json j = nlohmann::json::parse(read_all(p), nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) throw std::runtime_error(p.string() + ": not a valid JSON object");
  return j;
}

void StudyFolder::write_protocol(const nlohmann::json& protocol) const {
  util::write_file_atomic(dir_ / "protocol.json", protocol.dump(2) + "\n");
}

void StudyFolder::write_file(const std::string& name, const std::string& content) const {
  util::write_file_atomic(dir_ / name, content);
}

std::vector<std::string> StudyFolder::read_rows(const std::string& name, const std::string& header) const {
  const fs::path p = dir_ / name;
  if (!fs::exists(p)) return {};
  std::vector<std::string> lines = split_lines(read_all(p));
  if (lines.empty()) return {};
  if (lines.front() != header)
    throw std::runtime_error(p.string() + ": unexpected header '" + lines.front() + "' (expected '" + header + "')");
  lines.erase(lines.begin());
  std::erase_if(lines, [](const std::string& l) { return l.empty(); });
  return lines;
}

void StudyFolder::append_row(const std::string& name, const std::string& header, const std::string& row) const {
  if (row.find_first_of("\r\n") != std::string::npos)
    throw std::invalid_argument("study folder: a table row must be one line");
  std::string text = header + "\n";
  for (const std::string& r : read_rows(name, header)) text += r + "\n";
  text += row + "\n";
  util::write_file_atomic(dir_ / name, text);
}

void StudyFolder::remove(const std::vector<std::string>& names) const {
  for (const std::string& n : names) {
    if (n.empty() || n.find("..") != std::string::npos || fs::path(n).is_absolute())
      throw std::invalid_argument("study folder: refusing to remove '" + n + "'");
    fs::remove_all(dir_ / n);
  }
}

std::uint64_t mix_seed(std::uint64_t x) noexcept {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

std::vector<int> balanced_latin_row(int row, int n) {
  if (n < 2 || n % 2 != 0) throw std::invalid_argument("balanced_latin_row: n must be even and >= 2");
  std::vector<int> first(static_cast<std::size_t>(n));
  for (int i = 0, lo = 1, hi = n - 1; i < n; ++i) {
    if (i == 0)
      first[0] = 0;
    else if (i % 2 == 1)
      first[static_cast<std::size_t>(i)] = lo++;
    else
      first[static_cast<std::size_t>(i)] = hi--;
  }
  std::vector<int> out(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) out[static_cast<std::size_t>(i)] = (first[static_cast<std::size_t>(i)] + row % n + n) % n;
  return out;
}

void seeded_shuffle(std::vector<int>& v, std::uint64_t seed) {
  std::uint64_t state = seed;
  for (std::size_t i = v.size(); i > 1; --i) {
    const std::uint64_t range = i;  // j in [0, i)
    // Unbiased: draws in the top partial interval are rejected.
    const std::uint64_t limit = UINT64_MAX - UINT64_MAX % range;
    do state = mix_seed(state);
    while (state >= limit);
    std::swap(v[i - 1], v[static_cast<std::size_t>(state % range)]);
  }
}

std::array<int, 4> block_order(std::uint64_t seed, int subject_index) {
  if (subject_index < 0) throw std::invalid_argument("block_order: subject_index must be >= 0");
  // The group's order of the 4 rows, from its own stream (seed, group): a subject's order
  // depends only on the seed and its position.
  const std::uint64_t group = static_cast<std::uint64_t>(subject_index / 4);
  std::vector<int> rows{0, 1, 2, 3};
  seeded_shuffle(rows, mix_seed(seed ^ 0xC0FFEE5EEDull) + group * 0x9E3779B97F4A7C15ull);
  const std::vector<int> r = balanced_latin_row(rows[static_cast<std::size_t>(subject_index % 4)], 4);
  return {r[0], r[1], r[2], r[3]};
}

}  // namespace nudge::study
