// node with render_svg.cjs: where the chart bundles are, starting node (now or ahead, as
// SvgRenderer), handing it a job and collecting the SVG figures.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "internal.hpp"

extern char** environ;

namespace nudge::report {

using namespace detail;

namespace {

constexpr const char* kAssetFiles[] = {"vega.min.js", "vega-lite.min.js", "vega-embed.min.js", "render_svg.cjs"};

bool has_assets(const fs::path& dir) {
  if (dir.empty()) return false;
  std::error_code ec;
  for (const char* f : kAssetFiles)
    if (!fs::is_regular_file(dir / f, ec)) return false;
  return true;
}

fs::path executable_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path{} : exe.parent_path();
}

std::optional<fs::path> find_in_path(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "/usr/local/bin:/usr/bin:/bin");
  std::string d;
  while (std::getline(dirs, d, ':')) {
    if (d.empty()) continue;
    const fs::path candidate = fs::path(d) / name;
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return std::nullopt;
}

// Waits for node and turns its exit status and stderr into "" (success) or the reason.
std::string node_outcome(pid_t pid, const fs::path& node, const fs::path& err_file) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return "waitpid failed";
  std::string err;
  try {
    err = read_file(err_file);
  } catch (const std::exception&) {
  }
  std::error_code ec;
  fs::remove(err_file, ec);
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return "";
  if (err.size() > 2000) err = err.substr(0, 2000) + "...";
  return fmt::format("{} exited with status {}: {}", node.string(), WIFEXITED(status) ? WEXITSTATUS(status) : -1,
                     err);
}

// Runs `node render_svg.cjs job.json`; returns "" on success, else the reason.
std::string run_node(const fs::path& node, const fs::path& script, const fs::path& job, const fs::path& err_file) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::string a0 = node.string(), a1 = script.string(), a2 = job.string();
  char* argv[] = {a0.data(), a1.data(), a2.data(), nullptr};
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, node.c_str(), &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) return fmt::format("cannot start {}: {}", node.string(), std::strerror(rc));
  return node_outcome(pid, node, err_file);
}

// node as write_report finds it: options.node, $NUDGE_NODE, then PATH.
std::optional<fs::path> resolve_node(const ReportOptions& options) {
  if (!options.node.empty()) return options.node;
  if (const char* env = std::getenv("NUDGE_NODE"); env && *env) return fs::path(env);
  return find_in_path("node");
}

// Writes all of `text` to a pipe; false if the reader is gone. SIGPIPE is blocked for this
// thread during the write and a pending one consumed, so a dead node cannot kill nudge.
bool write_to_pipe(int fd, const std::string& text) {
  sigset_t pipe_set, old;
  sigemptyset(&pipe_set);
  sigaddset(&pipe_set, SIGPIPE);
  pthread_sigmask(SIG_BLOCK, &pipe_set, &old);
  bool ok = true;
  for (std::size_t done = 0; done < text.size();) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      ok = false;
      break;
    }
    done += static_cast<std::size_t>(n);
  }
  if (!ok && errno == EPIPE) {
    const timespec zero{0, 0};
    sigtimedwait(&pipe_set, nullptr, &zero);
  }
  pthread_sigmask(SIG_SETMASK, &old, nullptr);
  return ok;
}

}  // namespace

fs::path find_asset_dir(const ReportOptions& options) {
  std::vector<fs::path> candidates;
  if (!options.asset_dir.empty()) {
    if (has_assets(options.asset_dir)) return options.asset_dir;
    candidates.push_back(options.asset_dir);
  } else {
    if (const char* env = std::getenv("NUDGE_REPORT_ASSETS"); env && *env) candidates.emplace_back(env);
    // An installed program (bin/../share) uses its own assets, even where the build tree exists.
    if (const fs::path exe = executable_dir(); !exe.empty())
      candidates.push_back(exe.parent_path() / "share" / "nudge" / "report");
#ifdef NUDGE_REPORT_ASSETS_BUILD
    candidates.emplace_back(NUDGE_REPORT_ASSETS_BUILD);
#endif
#ifdef NUDGE_REPORT_ASSETS_INSTALL
    candidates.emplace_back(NUDGE_REPORT_ASSETS_INSTALL);
#endif
    for (const auto& c : candidates)
      if (has_assets(c)) return c;
  }
  std::string searched;
  for (const auto& c : candidates) searched += "\n  " + c.string();
  throw std::runtime_error(
      "report: the chart bundles (vega.min.js, vega-lite.min.js, vega-embed.min.js, render_svg.cjs) were not "
      "found; searched:" + searched +
      "\nRun `npm ci` in web/report (scripts/setup.sh does it), re-run cmake and rebuild, or set NUDGE_REPORT_ASSETS.");
}

std::shared_ptr<SvgRenderer> SvgRenderer::start(const ReportOptions& options, std::string* why) {
  auto fail = [&](std::string w) -> std::shared_ptr<SvgRenderer> {
    if (why) *why = std::move(w);
    return nullptr;
  };
  fs::path assets;
  try {
    assets = find_asset_dir(options);
  } catch (const std::exception& e) {
    return fail(e.what());
  }
  const std::optional<fs::path> node = resolve_node(options);
  if (!node || ::access(node->c_str(), X_OK) != 0)
    return fail(fmt::format("node not found{}", node ? " at " + node->string() : " on PATH"));
  char err_template[] = "/tmp/nudge-render-XXXXXX";
  const int err_fd = ::mkstemp(err_template);
  if (err_fd < 0) return fail(std::string("cannot create a temporary file: ") + std::strerror(errno));
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) {
    ::close(err_fd);
    ::unlink(err_template);
    return fail(std::string("pipe: ") + std::strerror(errno));
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[0], 0);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, err_fd, 2);
  const fs::path script = assets / "render_svg.cjs";
  std::string a0 = node->string(), a1 = script.string(), a2 = "--wait", a3 = assets.string();
  char* argv[] = {a0.data(), a1.data(), a2.data(), a3.data(), nullptr};
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, node->c_str(), &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(fds[0]);
  ::close(err_fd);
  if (rc != 0) {
    ::close(fds[1]);
    ::unlink(err_template);
    return fail(fmt::format("cannot start {}: {}", node->string(), std::strerror(rc)));
  }
  std::shared_ptr<SvgRenderer> r(new SvgRenderer());
  r->pid_ = pid;
  r->job_fd_ = fds[1];
  r->node_ = *node;
  r->err_file_ = err_template;
  return r;
}

std::string SvgRenderer::finish(bool cancelled) {
  if (pid_ < 0) return "this renderer has already rendered";
  ::close(job_fd_);  // end of the job text (none: cancelled)
  job_fd_ = -1;
  std::string outcome = node_outcome(pid_, node_, err_file_);
  pid_ = -1;
  if (!prepare_file_.empty()) {
    std::error_code ec;
    fs::remove(prepare_file_, ec);
  }
  return cancelled ? "" : outcome;
}

std::string SvgRenderer::prepare(const std::vector<std::string>& conditions, const ReportOptions& options) {
  if (pid_ < 0) return "this renderer has already rendered";
  if (!prepare_file_.empty()) return "this renderer is already prepared";
  char path[] = "/tmp/nudge-render-prepare-XXXXXX";
  const int fd = ::mkstemp(path);
  if (fd < 0) return std::string("cannot create a temporary file: ") + std::strerror(errno);
  ::close(fd);
  prepare_file_ = path;
  try {
    write_file(prepare_file_, json{{"prepare", true}, {"figures", figure_templates(conditions, options)}}.dump());
  } catch (const std::exception& e) {
    return e.what();
  }
  if (!write_to_pipe(job_fd_, prepare_file_.string() + "\n")) return "the renderer exited before it was prepared";
  return "";
}

std::string SvgRenderer::render(const fs::path& job) {
  if (pid_ < 0) return "this renderer has already rendered";
  if (!write_to_pipe(job_fd_, job.string() + "\n")) {
    const std::string outcome = finish(false);
    return outcome.empty() ? "the renderer exited before it was given the job" : outcome;
  }
  return finish(false);
}

SvgRenderer::~SvgRenderer() {
  if (pid_ >= 0) finish(true);
}

namespace detail {

void render_svgs(const json& figures, const fs::path& out_dir, const fs::path& assets, const ReportOptions& options,
                 ReportResult& result) {
  auto warn = [&](std::string w) { result.warnings.push_back(std::move(w)); };
  const std::optional<fs::path> node = resolve_node(options);
  if (!options.renderer && (!node || ::access(node->c_str(), X_OK) != 0)) {
    warn(fmt::format("node not found{}: the SVG figures were skipped (the HTML report is complete)",
                     node ? " at " + node->string() : " on PATH"));
    return;
  }
  const fs::path job_file = out_dir / ".render_job.json", result_file = out_dir / ".render_result.json";
  json job = {{"assets", assets.string()}, {"out_dir", out_dir.string()}, {"figures", figures},
              {"result_file", result_file.string()}};
  write_file(job_file, job.dump());
  std::error_code ec;
  fs::remove(result_file, ec);
  for (const auto& f : figures) fs::remove(out_dir / f["file"].get<std::string>());
  const std::string err = options.renderer
                              ? options.renderer->render(job_file)
                              : run_node(*node, assets / "render_svg.cjs", job_file, out_dir / ".render_stderr.txt");
  fs::remove(job_file, ec);
  if (fs::is_regular_file(result_file)) {
    try {
      result.svg_from_templates = json::parse(read_file(result_file)).value("from_templates", 0);
    } catch (const std::exception&) {
      // a diagnostic only: the figures themselves are checked below
    }
    fs::remove(result_file, ec);
  }
  if (!err.empty()) {
    warn("SVG figures were not rendered: " + err);
    return;
  }
  for (const auto& f : figures) {
    const fs::path svg = out_dir / f["file"].get<std::string>();
    if (fs::is_regular_file(svg)) result.svgs.push_back(svg);
    else warn(fmt::format("SVG renderer did not write {}", svg.string()));
  }
  result.svg_rendered = result.svgs.size() == figures.size();
}

}  // namespace detail

namespace {

std::optional<fs::path> resolve_rsvg(const ReportOptions& options) {
  if (!options.rsvg_convert.empty()) return options.rsvg_convert;
  if (const char* env = std::getenv("NUDGE_RSVG_CONVERT"); env && *env) return fs::path(env);
  return find_in_path("rsvg-convert");
}

}  // namespace

std::vector<fs::path> convert_svgs(const std::vector<fs::path>& svgs, const std::string& format,
                                   const ReportOptions& options, std::vector<std::string>& warnings) {
  if (svgs.empty()) return {};
  if (format != "png" && format != "pdf") throw std::invalid_argument("convert_svgs: format must be png or pdf");
  const std::optional<fs::path> rsvg = resolve_rsvg(options);
  if (!rsvg || ::access(rsvg->c_str(), X_OK) != 0) {
    warnings.push_back(fmt::format("rsvg-convert not found{}: no {} figures (apt-get install librsvg2-bin)",
                                   rsvg ? " at " + rsvg->string() : " on PATH", format));
    return {};
  }
  // One process per figure, all at once; each writes its own file and stderr.
  struct Job {
    fs::path out, err;
    pid_t pid = -1;
  };
  std::vector<Job> jobs;
  for (const auto& svg : svgs) {
    Job j;
    j.out = fs::path(svg).replace_extension(format);
    j.err = fs::path(svg).replace_extension(format + ".stderr");
    std::error_code ec;
    fs::remove(j.out, ec);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 2, j.err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    // PNG at 3x (about 288 dpi for the 96 dpi of the SVG's pixel sizes); PDF stays vector.
    std::vector<std::string> args = {rsvg->string(), "--format", format};
    if (format == "png") args.insert(args.end(), {"--zoom", "3"});
    args.insert(args.end(), {"--output", j.out.string(), svg.string()});
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const int rc = posix_spawn(&j.pid, rsvg->c_str(), &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (rc != 0) {
      warnings.push_back(fmt::format("cannot start {}: {}", rsvg->string(), std::strerror(rc)));
      j.pid = -1;
    }
    jobs.push_back(std::move(j));
  }
  std::vector<fs::path> written;
  for (const auto& j : jobs) {
    if (j.pid < 0) continue;
    const std::string err = node_outcome(j.pid, *rsvg, j.err);
    if (!err.empty()) warnings.push_back("rsvg-convert failed on " + j.out.filename().string() + ": " + err);
    else if (fs::is_regular_file(j.out)) written.push_back(j.out);
    else warnings.push_back(fmt::format("rsvg-convert did not write {}", j.out.string()));
  }
  return written;
}

RenderResult render_figures(const std::vector<FigureJob>& figures, const fs::path& out_dir, const ReportOptions& options) {
  const fs::path assets = find_asset_dir(options);
  json jobs = json::array();
  for (std::size_t i = 0; i < figures.size(); ++i) {
    json spec;
    try {
      spec = json::parse(figures[i].vega_lite);
    } catch (const json::parse_error& e) {
      throw std::invalid_argument(fmt::format("render_figures: {}: the spec is not valid JSON: {}", figures[i].file, e.what()));
    }
    jobs.push_back({{"id", fmt::format("figure{}", i)}, {"file", figures[i].file}, {"spec", std::move(spec)}});
  }
  fs::create_directories(out_dir);
  ReportResult r;
  if (!jobs.empty()) render_svgs(jobs, out_dir, assets, options, r);
  RenderResult out;
  out.svgs = r.svgs;
  out.from_templates = r.svg_from_templates;
  out.warnings = r.warnings;
  if (options.png) out.pngs = convert_svgs(out.svgs, "png", options, out.warnings);
  if (options.pdf) out.pdfs = convert_svgs(out.svgs, "pdf", options, out.warnings);
  return out;
}

}  // namespace nudge::report
