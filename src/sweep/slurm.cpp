#include "nudge/sweep/slurm.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace fs = std::filesystem;
using nlohmann::json;

namespace nudge::sweep {
namespace {

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string trim(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
  return s;
}

fs::path self_exe() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path("nudge") : p;
}

std::string array_spec(const std::vector<int>& shards) {
  std::string s;
  for (std::size_t i = 0; i < shards.size();) {
    std::size_t j = i;
    while (j + 1 < shards.size() && shards[j + 1] == shards[j] + 1) ++j;
    s += (s.empty() ? "" : ",") + std::to_string(shards[i]);
    if (j > i) s += "-" + std::to_string(shards[j]);
    i = j + 1;
  }
  return s;
}

json load_jobs(const fs::path& file) {
  std::ifstream in(file);
  if (!in) return json::array();
  try {
    return json::parse(in);
  } catch (const json::exception&) {
    return json::array();
  }
}

}  // namespace

int default_tasks(long studies) {
  const long t = (studies + 24) / 25;
  return static_cast<int>(std::max(1L, std::min(1000L, t)));
}

CommandResult run_command(const std::vector<std::string>& argv, double timeout_s) {
  CommandResult r;
  int out_pipe[2], err_pipe[2];
  if (::pipe2(out_pipe, O_CLOEXEC) != 0) return r;
  if (::pipe2(err_pipe, O_CLOEXEC) != 0) {
    ::close(out_pipe[0]);
    ::close(out_pipe[1]);
    return r;
  }
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(out_pipe[1], 1);
    ::dup2(err_pipe[1], 2);
    const int devnull = ::open("/dev/null", O_RDONLY);
    if (devnull >= 0) ::dup2(devnull, 0);
    ::execvp(args[0], args.data());
    std::fprintf(stderr, "%s: %s\n", args[0], std::strerror(errno));
    ::_exit(127);
  }
  ::close(out_pipe[1]);
  ::close(err_pipe[1]);
  if (pid < 0) {
    ::close(out_pipe[0]);
    ::close(err_pipe[0]);
    r.err = std::string("fork: ") + std::strerror(errno);
    return r;
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  pollfd fds[2] = {{out_pipe[0], POLLIN, 0}, {err_pipe[0], POLLIN, 0}};
  int open_fds = 2;
  bool killed = false;
  while (open_fds > 0) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      ::kill(pid, SIGKILL);
      killed = true;
      break;
    }
    if (::poll(fds, 2, static_cast<int>(std::min<long>(left.count(), 1000))) < 0 && errno != EINTR) break;
    for (pollfd& p : fds) {
      if (p.fd < 0 || !(p.revents & (POLLIN | POLLHUP | POLLERR))) continue;
      char buf[4096];
      const ssize_t n = ::read(p.fd, buf, sizeof buf);
      if (n > 0) {
        (&p == &fds[0] ? r.out : r.err).append(buf, static_cast<std::size_t>(n));
      } else {
        ::close(p.fd);
        p.fd = -1;
        --open_fds;
      }
    }
  }
  for (pollfd& p : fds)
    if (p.fd >= 0) ::close(p.fd);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (killed) {
    r.err += "\n(killed after " + std::to_string(static_cast<int>(timeout_s)) + " s)";
    return r;
  }
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

Submission submit(const Folder& f, const SlurmOptions& o, const std::vector<int>& shards_in) {
  if (f.shards <= 0) throw std::runtime_error(f.dir.string() + ": prepared for a local run, not for Slurm");
  std::vector<int> shards = shards_in;
  if (shards.empty())
    for (int k = 0; k < f.shards; ++k) shards.push_back(k);
  for (int k : shards)
    if (k < 0 || k >= f.shards)
      throw std::runtime_error("shard " + std::to_string(k) + " out of range [0, " + std::to_string(f.shards) + ")");
  const fs::path dir = fs::absolute(f.dir).lexically_normal();
  const fs::path sdir = dir / "slurm";
  std::error_code ec;
  fs::create_directories(sdir, ec);
  if (ec) throw std::runtime_error(sdir.string() + ": cannot create: " + ec.message());
  const fs::path exe = o.nudge.empty() ? self_exe() : fs::absolute(o.nudge);
  const int cpus = std::max(1, o.cpus_per_task);
  std::ostringstream sc;
  sc << "#!/bin/sh\n"
     << "# nudge sweep: one task runs one shard of the studies (docs/sweep.md). Written by nudge.\n"
     << "#SBATCH --job-name=nudge-sweep" << (f.plan.name.empty() ? "" : "-" + f.plan.name) << "\n"
     << "#SBATCH --array=0-" << f.shards - 1 << "\n"
     << "#SBATCH --output=" << (sdir / "task-%a-job%A.out").string() << "\n"
     << "#SBATCH --cpus-per-task=" << cpus << "\n";
  if (!o.partition.empty()) sc << "#SBATCH --partition=" << o.partition << "\n";
  if (!o.time.empty()) sc << "#SBATCH --time=" << o.time << "\n";
  for (const std::string& a : o.sbatch_args) sc << "#SBATCH " << a << "\n";
  sc << "exec " << shell_quote(exe.string()) << " sweep --run-shard \"$SLURM_ARRAY_TASK_ID\" --jobs \"${SLURM_CPUS_PER_TASK:-"
     << cpus << "}\" " << shell_quote(dir.string()) << "\n";
  const fs::path script = sdir / "sweep.sbatch";
  {
    AtomicFile out(script);
    out.write(sc.str());
    out.commit();
  }
  const std::string array = array_spec(shards);
  const CommandResult r = run_command({"sbatch", "--parsable", "--array=" + array, script.string()}, 120.0);
  if (r.status != 0) {
    std::string why = trim(r.err.empty() ? r.out : r.err);
    if (r.status == 127) why = "sbatch not found: install Slurm's clients (Debian: slurm-client) or run without --slurm";
    throw std::runtime_error("sbatch could not submit the job array (nothing was submitted): " + why);
  }
  Submission s;
  s.job_id = trim(r.out);
  if (const auto semi = s.job_id.find(';'); semi != std::string::npos) s.job_id.resize(semi);  // "id;cluster"
  s.array = array;
  json jobs = load_jobs(sdir / "jobs.json");
  jobs.push_back({{"job_id", s.job_id}, {"array", array}});
  AtomicFile out(sdir / "jobs.json");
  out.write(jobs.dump(1) + "\n");
  out.commit();
  return s;
}

std::map<int, std::string> queued_tasks(const Folder& f, std::string* error) {
  std::map<int, std::string> out;
  const json jobs = load_jobs(f.dir / "slurm" / "jobs.json");
  if (jobs.empty()) return out;
  std::string ids;
  for (const json& j : jobs) ids += (ids.empty() ? "" : ",") + j.value("job_id", std::string());
  const CommandResult r = run_command({"squeue", "-h", "-r", "-j", ids, "-o", "%K %T"}, 60.0);
  if (r.status != 0) {
    // squeue says "Invalid job id specified" once every job has left its memory.
    if (r.err.find("Invalid job id") != std::string::npos) return out;
    if (error) *error = trim(r.err.empty() ? r.out : r.err);
    return out;
  }
  std::istringstream in(r.out);
  std::string task, state;
  while (in >> task >> state) {
    try {
      out[std::stoi(task)] = state;
    } catch (const std::exception&) {
    }
  }
  return out;
}

}  // namespace nudge::sweep
