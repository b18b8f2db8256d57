#include "nudge/sweep/run.hpp"

#include <fcntl.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <Eigen/Core>
#include <algorithm>
#include <atomic>
#include <charconv>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "nudge/study/runner.hpp"
#include "nudge/sweep/power.hpp"
#include "nudge/sweep/table.hpp"

#ifndef NUDGE_VERSION
#define NUDGE_VERSION "unknown"
#endif

namespace fs = std::filesystem;
using nlohmann::json;

namespace nudge::sweep {
namespace {

constexpr const char* kFormat = "nudge-sweep 1";

std::string errno_text() { return std::strerror(errno); }

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error(p.string() + ": cannot open: " + errno_text());
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void fsync_dir(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

void write_all(int fd, const char* data, std::size_t n, const fs::path& what) {
  std::size_t done = 0;
  while (done < n) {
    const ssize_t w = ::write(fd, data + done, n - done);
    if (w < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(what.string() + ": write failed: " + errno_text());
    }
    done += static_cast<std::size_t>(w);
  }
}

void write_file(const fs::path& p, const std::string& text) {
  AtomicFile f(p);
  f.write(text);
  f.commit();
}

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

std::string shard_name(int shard) { return shard < 0 ? "local" : "shard_" + std::to_string(shard); }

int usable_cores() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0) return std::max(1, CPU_COUNT(&set));
  return std::max(1u, std::thread::hardware_concurrency());
}

// The journal of one run (local.csv or shard_K.csv): the header, then whole rows. Opening an
// existing journal cuts a row left unfinished by a kill (no '\n' yet) so appends stay whole.
class Journal {
 public:
  Journal(const fs::path& path, const std::string& header) : path_(path) {
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (fd_ < 0) throw std::runtime_error(path.string() + ": cannot open the journal: " + errno_text());
    struct stat st {};
    ::fstat(fd_, &st);
    if (st.st_size < static_cast<off_t>(header.size())) {
      // New, or killed while its header was being written: (re)start it.
      std::string head(static_cast<std::size_t>(st.st_size), '\0');
      if (::pread(fd_, head.data(), head.size(), 0) != st.st_size || header.compare(0, head.size(), head) != 0)
        throw std::runtime_error(path.string() + ": its header is not this sweep's (another sweep's journal?)");
      if (::ftruncate(fd_, 0) != 0) throw std::runtime_error(path.string() + ": cannot truncate: " + errno_text());
      append(header);
      return;
    }
    std::string head(header.size(), '\0');
    if (::pread(fd_, head.data(), head.size(), 0) != static_cast<ssize_t>(head.size()) || head != header)
      throw std::runtime_error(path.string() + ": its header is not this sweep's (another sweep's journal?)");
    // The end of the last whole row: the last '\n', looked for backwards from the end.
    off_t end = st.st_size;
    char buf[4096];
    while (end > 0) {
      const off_t from = std::max<off_t>(0, end - static_cast<off_t>(sizeof buf));
      const ssize_t got = ::pread(fd_, buf, static_cast<std::size_t>(end - from), from);
      if (got != end - from) throw std::runtime_error(path.string() + ": read failed: " + errno_text());
      ssize_t i = got - 1;
      while (i >= 0 && buf[i] != '\n') --i;
      if (i >= 0) {
        end = from + i + 1;
        break;
      }
      end = from;
    }
    if (end < st.st_size && ::ftruncate(fd_, end) != 0)
      throw std::runtime_error(path.string() + ": cannot cut the unfinished last row: " + errno_text());
  }
  ~Journal() {
    if (fd_ >= 0) ::close(fd_);
  }
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;
  // One whole row, in one write(): a kill leaves it whole or cut short, never interleaved.
  // fdatasync'ed at most every 0.2 s (a crash of the machine, not of the process, can lose
  // the last rows; they are then simply run again), and by finish().
  void append(const std::string& line) {
    std::lock_guard<std::mutex> lock(mutex_);
    write_all(fd_, line.data(), line.size(), path_);
    const auto now = std::chrono::steady_clock::now();
    if (now - last_sync_ >= std::chrono::milliseconds(200)) {
      sync();
      last_sync_ = now;
    }
  }
  void finish() {
    std::lock_guard<std::mutex> lock(mutex_);
    sync();
  }

 private:
  void sync() {
    if (::fdatasync(fd_) != 0) throw std::runtime_error(path_.string() + ": fdatasync failed: " + errno_text());
  }
  fs::path path_;
  int fd_ = -1;
  std::mutex mutex_;
  std::chrono::steady_clock::time_point last_sync_{};
};

// Every whole, valid row of a journal: f(study, offset, length). Rows for studies outside
// [0, n) or with the wrong number of fields are skipped (they cannot come from this sweep).
void scan_journal(const fs::path& path, const std::string& header, long n, std::size_t fields,
                  const std::function<void(long, std::uint64_t, std::uint32_t)>& f) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return;
  std::string line;
  std::uint64_t offset = 0;
  if (!std::getline(in, line)) return;
  if (line + "\n" != header) return;
  offset += line.size() + 1;
  while (std::getline(in, line)) {
    const bool whole = !in.eof();  // getline stopped at a '\n'
    const std::uint64_t at = offset;
    offset += line.size() + 1;
    if (!whole) break;
    long study = -1;
    const auto comma = line.find(',');
    if (comma == std::string::npos) continue;
    if (std::from_chars(line.data(), line.data() + comma, study).ec != std::errc() || study < 0 || study >= n)
      continue;
    std::size_t count = 1;
    bool quoted = false;
    for (char c : line) {
      if (c == '"') quoted = !quoted;
      else if (c == ',' && !quoted) ++count;
    }
    if (count != fields) continue;
    f(study, at, static_cast<std::uint32_t>(line.size() + 1));
  }
}

std::vector<fs::path> journals(const fs::path& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir / "shards", ec))
    if (e.is_regular_file() && e.path().extension() == ".csv") out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

// Which studies some journal already holds.
std::vector<char> present(const Folder& f, const std::vector<fs::path>& files) {
  const std::string header = header_line(f.plan);
  const std::size_t fields = columns(f.plan).size();
  std::vector<char> have(static_cast<std::size_t>(f.plan.studies()), 0);
  for (const fs::path& j : files)
    scan_journal(j, header, f.plan.studies(), fields, [&](long s, std::uint64_t, std::uint32_t) { have[s] = 1; });
  return have;
}

void print_progress(long done, long total, double elapsed_s, double eta_s) {
  const int width = 30;
  const int filled = total > 0 ? static_cast<int>(done * width / total) : width;
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.resize(width, '.');
  char eta[32] = "";
  if (eta_s >= 0) {
    const long e = static_cast<long>(eta_s + 0.5);
    std::snprintf(eta, sizeof eta, "ETA %ldh%02ldm%02lds", e / 3600, (e / 60) % 60, e % 60);
  }
  std::fprintf(stderr, "\r  [%s] %ld/%ld studies  %.0f s  %s   ", bar.c_str(), done, total, elapsed_s, eta);
  std::fflush(stderr);
}

// Runs `todo` on `jobs` threads into `journal`; throws the first failure after the others
// have finished the study they were on.
void run_studies(const Folder& f, const std::vector<long>& todo, Journal& journal, const RunOptions& o) {
  const int jobs = std::max(1, std::min<int>(o.jobs > 0 ? o.jobs : usable_cores(), static_cast<int>(todo.size())));
  double total_cost = 0.0;
  for (long s : todo) total_cost += f.plan.points[f.plan.point_of(s)].cost;
  std::atomic<std::size_t> next{0};
  std::atomic<long> done{0};
  std::atomic<bool> stop{false};
  std::mutex m;
  std::condition_variable cv;
  double done_cost = 0.0;
  std::string first_error;
  auto worker = [&] {
    for (std::size_t i = next++; i < todo.size() && !stop; i = next++) {
      const long s = todo[i];
      try {
        journal.append(run_one(f, s));
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(m);
        if (first_error.empty()) {
          first_error = "study " + std::to_string(s) + " (point " + std::to_string(f.plan.point_of(s)) +
                        ", replicate " + std::to_string(f.plan.replicate_of(s)) + ") failed: " + e.what();
          if (f.plan.kind == StudyKind::kVirtual)
            first_error += "\n  rerun it alone (in " + f.dir.string() + "): " + f.plan.study_command(s);
        }
        stop = true;
        cv.notify_all();
        return;
      }
      {
        std::lock_guard<std::mutex> lock(m);
        done_cost += f.plan.points[f.plan.point_of(s)].cost;
      }
      ++done;
      cv.notify_all();
    }
  };
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::thread> pool;
  for (int i = 0; i < jobs; ++i) pool.emplace_back(worker);
  if (o.progress) {
    std::unique_lock<std::mutex> lock(m);
    while (done.load() < static_cast<long>(todo.size()) && !stop) {
      cv.wait_for(lock, std::chrono::milliseconds(500));
      const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const double eta = done_cost > 0 ? el * (total_cost - done_cost) / done_cost : -1.0;
      print_progress(done.load(), static_cast<long>(todo.size()), el, eta);
    }
  }
  for (auto& t : pool) t.join();
  if (o.progress) {
    print_progress(done.load(), static_cast<long>(todo.size()),
                   std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 0.0);
    std::fprintf(stderr, "\n");
  }
  if (!first_error.empty()) throw std::runtime_error(first_error);
}

json provenance() {
  return {{"nudge_version", NUDGE_VERSION},
          {"build_id", build_id()},
          {"compiler", __VERSION__},
          {"eigen", std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) + "." +
                        std::to_string(EIGEN_MINOR_VERSION)},
          {"created_utc", utc_now()}};
}

}  // namespace

// ---- AtomicFile ----------------------------------------------------------------------------

AtomicFile::AtomicFile(fs::path path) : path_(std::move(path)), tmp_(path_.string() + ".tmp") {
  fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::runtime_error(tmp_.string() + ": cannot create: " + errno_text());
}

AtomicFile::~AtomicFile() {
  if (fd_ >= 0) {
    ::close(fd_);
    ::unlink(tmp_.c_str());
  }
}

void AtomicFile::flush() {
  write_all(fd_, buf_.data(), buf_.size(), tmp_);
  buf_.clear();
}

void AtomicFile::write(const std::string& text) {
  buf_ += text;
  if (buf_.size() >= (1u << 16)) flush();
}

void AtomicFile::commit() {
  flush();
  if (::fsync(fd_) != 0) throw std::runtime_error(tmp_.string() + ": fsync failed: " + errno_text());
  if (::close(fd_) != 0) {
    fd_ = -1;
    ::unlink(tmp_.c_str());
    throw std::runtime_error(tmp_.string() + ": close failed: " + errno_text());
  }
  fd_ = -1;
  if (::rename(tmp_.c_str(), path_.c_str()) != 0) {
    ::unlink(tmp_.c_str());
    throw std::runtime_error(path_.string() + ": cannot rename into place: " + errno_text());
  }
  fsync_dir(path_.parent_path().empty() ? fs::path(".") : path_.parent_path());
}

// ---- folder --------------------------------------------------------------------------------

std::string build_id() {
  static const std::string id = [] {
    std::ifstream in("/proc/self/exe", std::ios::binary);
    std::uint64_t h = 0xcbf29ce484222325ULL;
    char buf[1 << 16];
    while (in) {
      in.read(buf, sizeof buf);
      for (std::streamsize i = 0; i < in.gcount(); ++i) h = (h ^ static_cast<unsigned char>(buf[i])) * 0x100000001b3ULL;
    }
    char hex[20];
    std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
    return std::string(hex);
  }();
  return id;
}

void prepare_folder(const SweepPlan& plan, const Spec& spec, const fs::path& dir, bool resume, int shards,
                    const std::string& command_line) {
  const fs::path sj = dir / "sweep.json";
  const json pj = to_json(plan);
  std::error_code ec;
  if (fs::exists(sj, ec)) {
    if (!resume)
      throw std::runtime_error(dir.string() + " already holds a sweep (sweep.json): use --resume to finish it, or another --out");
    const Folder old = open_folder(dir);
    json a = to_json(old.plan), b = pj;
    if (a != b)
      throw std::runtime_error(dir.string() + ": the folder holds another sweep (its plan differs from " + spec.file +
                               "): use another --out");
    if (old.shards != shards && shards > 0)
      throw std::runtime_error(dir.string() + ": the folder was prepared for " +
                               (old.shards == 0 ? std::string("a local run") : std::to_string(old.shards) + " Slurm tasks"));
    return;
  }
  if (fs::exists(dir, ec) && !fs::is_empty(dir, ec))
    throw std::runtime_error(dir.string() + ": the folder is not empty and holds no sweep (no sweep.json): give a new " +
                             "or empty folder to --out");
  fs::create_directories(dir / "configs", ec);
  if (ec) throw std::runtime_error(dir.string() + ": cannot create the sweep folder: " + ec.message());
  fs::create_directories(dir / "shards", ec);
  if (ec) throw std::runtime_error((dir / "shards").string() + ": cannot create: " + ec.message());
  write_file(dir / "spec.yaml", spec.text);
  for (const PointPlan& p : plan.points)
    if (plan.kind == StudyKind::kVirtual) write_file(dir / p.config, p.config_yaml);
  json j;
  j["format"] = kFormat;
  j["spec_file"] = spec.file;
  j["command_line"] = command_line;
  j["provenance"] = provenance();
  j["shards"] = shards;
  j["columns"] = columns(plan);
  j["plan"] = pj;
  write_file(sj, j.dump(1) + "\n");  // last: its presence marks a prepared folder
}

Folder open_folder(const fs::path& dir, bool check_build) {
  const fs::path sj = dir / "sweep.json";
  if (!fs::exists(sj)) throw std::runtime_error(dir.string() + ": not a sweep folder (no sweep.json)");
  json j;
  try {
    j = json::parse(read_text(sj));
  } catch (const json::exception& e) {
    throw std::runtime_error(sj.string() + ": unreadable: " + e.what());
  }
  if (j.value("format", "") != kFormat) throw std::runtime_error(sj.string() + ": not a " + std::string(kFormat) + " file");
  Folder f;
  f.dir = dir;
  f.plan = plan_from_json(j.at("plan"));
  f.shards = j.value("shards", 0);
  f.provenance = j.value("provenance", json::object());
  const std::string made_by = f.provenance.value("build_id", "");
  if (check_build && made_by != build_id())
    throw std::runtime_error(sj.string() + ": the sweep was prepared by another nudge build (build id " + made_by +
                             ", this one is " + build_id() +
                             "): its studies would not be comparable; run it with the same nudge, or start a new "
                             "sweep in another folder");
  return f;
}

// ---- studies -------------------------------------------------------------------------------

std::string run_one(const Folder& f, long s) {
  const SweepPlan& plan = f.plan;
  const PointPlan& p = plan.points[plan.point_of(s)];
  if (plan.kind == StudyKind::kSynthetic)
    return row_line(plan, s, synthetic_stats(p.synthetic_dz, std::stoi(p.options.at("subjects")), plan.seed_of(s)), "");
  study::StudyOptions o = plan.study_options(s, f.dir);
  if (plan.logs) {
    char name[32];
    std::snprintf(name, sizeof name, "s%06ld", s);
    o.out_dir = (f.dir / "studies" / name).string();
    o.resume = fs::exists(fs::path(o.out_dir) / "protocol.json");
  } else {
    o.in_memory = true;
  }
  const study::StudySummary sum = study::run_study(o);
  return row_line(plan, s, sum.stats_json, sum.trials_csv);
}

RunSummary run_local(const Folder& f, const RunOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  RunSummary r;
  r.studies = f.plan.studies();
  const std::vector<char> have = present(f, journals(f.dir));
  std::vector<long> todo;
  for (long s = 0; s < r.studies; ++s)
    if (!have[s]) todo.push_back(s);
  r.kept = r.studies - static_cast<long>(todo.size());
  if (!todo.empty()) {
    Journal journal(f.dir / "shards" / "local.csv", header_line(f.plan));
    run_studies(f, todo, journal, o);
    journal.finish();
  }
  r.run = static_cast<long>(todo.size());
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

bool run_shard(const Folder& f, int shard, const RunOptions& o) {
  if (f.shards <= 0) throw std::runtime_error(f.dir.string() + ": not a Slurm sweep (prepared for a local run)");
  if (shard < 0 || shard >= f.shards)
    throw std::runtime_error("shard " + std::to_string(shard) + " out of range [0, " + std::to_string(f.shards) + ")");
  const fs::path base = f.dir / "shards" / shard_name(shard);
  const fs::path journal_path = base.string() + ".csv", done_path = base.string() + ".done",
                 failed_path = base.string() + ".failed";
  std::error_code ec;
  fs::remove(failed_path, ec);
  try {
    std::vector<char> have(static_cast<std::size_t>(f.plan.studies()), 0);
    scan_journal(journal_path, header_line(f.plan), f.plan.studies(), columns(f.plan).size(),
                 [&](long s, std::uint64_t, std::uint32_t) { have[s] = 1; });
    std::vector<long> todo;
    long expected = 0;
    for (long s = shard; s < f.plan.studies(); s += f.shards) {
      ++expected;
      if (!have[s]) todo.push_back(s);
    }
    {
      Journal journal(journal_path, header_line(f.plan));
      if (!todo.empty()) run_studies(f, todo, journal, o);
      journal.finish();
    }
    // Done only when the journal, read back, holds every study of the shard.
    std::vector<char> back(static_cast<std::size_t>(f.plan.studies()), 0);
    long n = 0;
    scan_journal(journal_path, header_line(f.plan), f.plan.studies(), columns(f.plan).size(),
                 [&](long s, std::uint64_t, std::uint32_t) {
                   if (s % f.shards == shard && !back[s]) back[s] = 1, ++n;
                 });
    if (n != expected)
      throw std::runtime_error(journal_path.string() + ": " + std::to_string(n) + " of " + std::to_string(expected) +
                               " studies after the run");
    write_file(done_path, json({{"shard", shard}, {"studies", expected}, {"finished_utc", utc_now()}}).dump() + "\n");
  } catch (const std::exception& e) {
    try {
      write_file(failed_path, std::string(e.what()) + "\n");
    } catch (...) {
    }
    throw;
  }
  // The last task to finish merges: decided under a lock so exactly one sees every marker.
  const fs::path lock_path = f.dir / "shards" / ".lock";
  const int fd = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error(lock_path.string() + ": " + errno_text());
  struct flock fl {};
  fl.l_type = F_WRLCK;
  fl.l_whence = SEEK_SET;
  while (::fcntl(fd, F_SETLKW, &fl) != 0 && errno == EINTR) {
  }
  bool all = true;
  for (int k = 0; k < f.shards && all; ++k) all = fs::exists(f.dir / "shards" / (shard_name(k) + ".done"));
  const fs::path claimed = f.dir / "shards" / ".merged";
  bool mine = false;
  if (all && !fs::exists(claimed)) {
    std::ofstream(claimed) << shard << "\n";
    mine = true;
  }
  ::close(fd);  // releases the lock
  return mine;
}

std::vector<ShardState> shard_states(const Folder& f) {
  std::vector<ShardState> out;
  if (f.shards <= 0) return out;
  for (int k = 0; k < f.shards; ++k) {
    ShardState st;
    st.shard = k;
    for (long s = k; s < f.plan.studies(); s += f.shards) ++st.expected;
    const fs::path base = f.dir / "shards" / shard_name(k);
    std::vector<char> seen(static_cast<std::size_t>(f.plan.studies()), 0);
    scan_journal(base.string() + ".csv", header_line(f.plan), f.plan.studies(), columns(f.plan).size(),
                 [&](long s, std::uint64_t, std::uint32_t) {
                   if (s % f.shards == k && !seen[s]) seen[s] = 1, ++st.present;
                 });
    st.done = fs::exists(base.string() + ".done");
    st.failed = fs::exists(base.string() + ".failed");
    if (st.failed) {
      st.error = read_text(base.string() + ".failed");
      while (!st.error.empty() && st.error.back() == '\n') st.error.pop_back();
    }
    out.push_back(st);
  }
  return out;
}

Completeness completeness(const Folder& f) {
  Completeness c;
  c.studies = f.plan.studies();
  const std::vector<char> have = present(f, journals(f.dir));
  for (long s = 0; s < c.studies; ++s) {
    if (have[s]) ++c.present;
    else if (c.missing.size() < 20) c.missing.push_back(s);
  }
  return c;
}

void merge(const Folder& f) {
  const long n = f.plan.studies();
  const std::string header = header_line(f.plan);
  const std::size_t fields = columns(f.plan).size();
  struct Loc {
    std::int32_t file = -1;
    std::uint32_t len = 0;
    std::uint64_t offset = 0;
  };
  std::vector<Loc> loc(static_cast<std::size_t>(n));
  const std::vector<fs::path> files = journals(f.dir);
  // Enough descriptors for every journal (a job array may have many tasks).
  struct rlimit rl {};
  if (::getrlimit(RLIMIT_NOFILE, &rl) == 0 && rl.rlim_cur < rl.rlim_max && rl.rlim_cur < files.size() + 64) {
    rl.rlim_cur = std::min<rlim_t>(rl.rlim_max, files.size() + 64);
    ::setrlimit(RLIMIT_NOFILE, &rl);
  }
  std::vector<int> fds;
  struct Closer {
    std::vector<int>& v;
    ~Closer() {
      for (int fd : v) ::close(fd);
    }
  } closer{fds};
  auto read_at = [&](const Loc& l) {
    std::string s(l.len, '\0');
    if (::pread(fds[l.file], s.data(), l.len, static_cast<off_t>(l.offset)) != static_cast<ssize_t>(l.len))
      throw std::runtime_error(files[l.file].string() + ": read failed: " + errno_text());
    return s;
  };
  for (std::size_t i = 0; i < files.size(); ++i) {
    const int fd = ::open(files[i].c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) throw std::runtime_error(files[i].string() + ": cannot open: " + errno_text());
    fds.push_back(fd);
    scan_journal(files[i], header, n, fields, [&](long s, std::uint64_t off, std::uint32_t len) {
      Loc here{static_cast<std::int32_t>(i), len, off};
      if (loc[s].file < 0) {
        loc[s] = here;
        return;
      }
      // Seen twice (a resumed or resubmitted run): the studies are deterministic, so the
      // rows must be the same bytes.
      if (read_at(loc[s]) != read_at(here))
        throw std::runtime_error("study " + std::to_string(s) + " has two different rows (" + files[loc[s].file].string() +
                                 ", " + files[i].string() + "): the results are not reproducible; not merged");
    });
  }
  std::vector<long> missing;
  for (long s = 0; s < n; ++s)
    if (loc[s].file < 0) missing.push_back(s);
  if (!missing.empty()) {
    std::string list;
    for (std::size_t i = 0; i < missing.size() && i < 10; ++i) list += (i ? ", " : "") + std::to_string(missing[i]);
    if (missing.size() > 10) list += ", ...";
    throw std::runtime_error(f.dir.string() + ": " + std::to_string(missing.size()) + " of " + std::to_string(n) +
                             " studies have no result yet (studies " + list + "); studies.csv not written");
  }
  AtomicFile out(f.dir / "studies.csv");
  out.write(header);
  for (long s = 0; s < n; ++s) out.write(read_at(loc[s]));
  out.commit();
}

}  // namespace nudge::sweep
