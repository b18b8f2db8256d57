// The command-line convention of `nudge`, checked for every subcommand the built program
// lists in `nudge --help` (a new command is checked without touching this file):
// help produced by the shared formatter (defaults shown, choices listed, no CLI11
// internals), the common options, option names, the same name meaning the same kind of
// value everywhere, usage errors (exit 2, `nudge <cmd>: error:` on stderr), --device listing
// every backend the devices library knows, --version with the commit, logs on stderr with
// NO_COLOR respected, and the generated man pages and bash completion.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "command.hpp"
#include "nudge/devices/backends.hpp"

using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;

namespace {

struct Result {
  int exit_code = -1;
  std::string out, err;
};

std::string temp_path(const std::string& name) {
  return std::string(::testing::TempDir()) + "/nudge_cli_" + std::to_string(::getpid()) + "_" + name;
}

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  return {std::istreambuf_iterator<char>(f), {}};
}

// Runs `sh -c "<prefix> nudge <args>"` with stdin from /dev/null; stdout and stderr apart.
Result run_shell(const std::string& command) {
  const std::string err = temp_path("err.txt");
  const std::string cmd = command + " < /dev/null 2> '" + err + "'";
  Result r;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int status = ::pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = slurp(err);
  std::remove(err.c_str());
  return r;
}

Result run_nudge(const std::string& args, const std::string& env = "") {
  return run_shell(env + (env.empty() ? "" : " ") + "'" + NUDGE_BINARY + "' " + args);
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> v;
  std::istringstream s(text);
  for (std::string line; std::getline(s, line);) v.push_back(line);
  return v;
}

// The commands listed under "Subcommands:" in `nudge --help`.
const std::vector<std::string>& commands() {
  static const std::vector<std::string> list = [] {
    std::vector<std::string> v;
    bool in = false;
    for (const auto& line : lines_of(run_nudge("--help").out)) {
      if (line.rfind("Subcommands:", 0) == 0) {
        in = true;
        continue;
      }
      std::smatch m;
      if (in && std::regex_search(line, m, std::regex("^  ([a-z][a-z0-9-]*)  +\\S")))
        v.push_back(m[1]);
      else if (in && !line.empty() && line[0] != ' ')
        in = false;
    }
    return v;
  }();
  return list;
}

// One option entry of a help text: "  -q, --quiet    Only warnings ..." (the description may
// be on the next line, indented, when the names are long).
struct Entry {
  std::vector<std::string> names;  // "-q", "--quiet"
  std::string metavar;             // "INT", "{a,b}", "" for a flag
  std::string description;
  std::string line;
};

std::vector<Entry> option_entries(const std::string& help) {
  std::vector<Entry> entries;
  const auto lines = lines_of(help);
  const std::regex head("^  (-[^ ].*?)(?:  +(\\S.*))?$");
  for (std::size_t i = 0; i < lines.size(); ++i) {
    std::smatch m;
    if (!std::regex_match(lines[i], m, head)) continue;
    Entry e;
    e.line = lines[i];
    e.description = m[2];
    if (e.description.empty() && i + 1 < lines.size() && lines[i + 1].rfind("          ", 0) == 0) {
      e.description = lines[i + 1].substr(lines[i + 1].find_first_not_of(' '));
      e.line += "\n" + lines[i + 1];
    }
    // "-q, --quiet" or "--subjects INT" or "--q FLOAT ..."
    std::istringstream words(m[1].str());
    std::string w, rest;
    while (words >> w) {
      if (w.back() == ',') w.pop_back();
      if (rest.empty() && w[0] == '-') e.names.push_back(w);
      else rest += (rest.empty() ? "" : " ") + w;
    }
    e.metavar = rest;
    entries.push_back(e);
  }
  return entries;
}

const std::map<std::string, std::string>& helps() {
  static const std::map<std::string, std::string> h = [] {
    std::map<std::string, std::string> m;
    for (const auto& c : commands()) m[c] = run_nudge(c + " --help").out;
    return m;
  }();
  return h;
}

// "Number of subjects", "--operator: ...", "SCHED_FIFO priority", "trials.csv (...)": a
// capital, an option, or a name that keeps its case (an identifier or a file name).
bool starts_like_a_sentence(const std::string& d) {
  if (d.empty()) return false;
  if (std::isupper(static_cast<unsigned char>(d[0])) || std::isdigit(static_cast<unsigned char>(d[0])) ||
      d[0] == '-' || d[0] == '"')
    return true;
  const std::string word = d.substr(0, d.find_first_of(" :,"));
  return word.find_first_of("._/") != std::string::npos;
}

TEST(CliConventions, ListsTheCommands) {
  const auto& c = commands();
  ASSERT_GE(c.size(), 10u) << run_nudge("--help").out;
  for (const char* known : {"study", "analyze", "report", "trial", "loop", "demo", "kinematics", "completion"})
    EXPECT_NE(std::find(c.begin(), c.end(), known), c.end()) << known;
}

TEST(CliConventions, EveryHelpFollowsTheConvention) {
  const std::regex long_name("^--[a-z0-9]+(-[a-z0-9]+)*$"), short_name("^-[a-zA-Z]$");
  for (const auto& c : commands()) {
    SCOPED_TRACE("nudge " + c + " --help");
    const Result r = run_nudge(c + " --help");
    EXPECT_EQ(r.exit_code, 0);
    EXPECT_EQ(r.err, "");
    EXPECT_THAT(r.out, HasSubstr("Usage: nudge " + c));
    // CLI11 internals that must not leak into help.
    for (const char* noise : {"\\{(true|false)\\}", "\\w->\\w", "\\bENUM\\b", "\\b(TEXT|INT|FLOAT|UINT|NUMBER):",
                              "UINT64", "Excludes:", "Needs:", "value in \\{", "\\bREQUIRED\\b", " OR \\{",
                              "NONNEGATIVE", "POSITIVE"})
      EXPECT_FALSE(std::regex_search(r.out, std::regex(noise))) << noise;
    const auto entries = option_entries(r.out);
    std::set<std::string> names;
    for (const auto& e : entries) {
      SCOPED_TRACE(e.line);
      EXPECT_FALSE(e.description.empty());
      EXPECT_TRUE(starts_like_a_sentence(e.description)) << "a description starts with a capital";
      for (const auto& n : e.names) {
        EXPECT_TRUE(std::regex_match(n, long_name) || std::regex_match(n, short_name)) << n;
        names.insert(n);
      }
      // Numbers and choices always have a value: it must be shown.
      const bool numeric = e.metavar == "INT" || e.metavar == "UINT" || e.metavar == "FLOAT";
      const bool choice = e.metavar.rfind("{", 0) == 0 && e.metavar.find("...") == std::string::npos;
      if (numeric || choice) {
        EXPECT_TRUE(e.description.find("[default: ") != std::string::npos ||
                    e.description.find("[required]") != std::string::npos)
            << "no default shown";
      }
    }
    for (const char* common : {"-h", "--help", "-q", "--quiet", "-v", "--verbose"})
      EXPECT_EQ(names.count(common), 1u) << common;
    EXPECT_THAT(r.out, HasSubstr("Common options:"));
  }
  // The one-line descriptions in `nudge --help`.
  for (const auto& line : lines_of(run_nudge("--help").out)) {
    std::smatch m;
    if (std::regex_match(line, m, std::regex("^  ([a-z][a-z0-9-]*)  +(\\S.*)$"))) {
      EXPECT_TRUE(starts_like_a_sentence(m[2])) << line;
    }
  }
}

TEST(CliConventions, SameOptionNameSameKindOfValue) {
  // An option spelled the same in two commands takes the same kind of value: --config is a
  // FILE everywhere, --duration a FLOAT, --seed a UINT... (--device lists differ by command).
  std::map<std::string, std::map<std::string, std::string>> kinds;  // name -> metavar -> command
  for (const auto& [c, help] : helps())
    for (const auto& e : option_entries(help))
      for (const auto& n : e.names) {
        std::string kind = e.metavar;
        if (n == "--device" || n == "--slave") kind = kind.empty() ? kind : "{...}";
        kinds[n].emplace(kind, c);
      }
  for (const auto& [name, by_kind] : kinds) {
    if (by_kind.size() <= 1) continue;
    std::string seen;
    for (const auto& [kind, c] : by_kind) seen += "  nudge " + c + " " + name + " " + kind + "\n";
    ADD_FAILURE() << name << " takes different kinds of value:\n" << seen;
  }
}

TEST(CliConventions, UsageErrorsExitWith2OnStderr) {
  for (const auto& c : commands()) {
    SCOPED_TRACE("nudge " + c);
    const Result r = run_nudge(c + " --no-such-option-xyz");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.out, "");
    EXPECT_THAT(r.err, StartsWith("nudge " + c + ": error: "));
  }
  const Result none = run_nudge("");
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_THAT(none.err, StartsWith("nudge: error: "));
  const Result unknown = run_nudge("no-such-command");
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_THAT(unknown.err, StartsWith("nudge: error: "));
  // A value the option's check refuses.
  const Result bad = run_nudge("study --subjects 2");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_THAT(bad.err, StartsWith("nudge study: error: --subjects: "));
}

TEST(CliConventions, RenamedOptionsKeepTheirOldSpellingHidden) {
  // --seconds became --duration (as in console, master, slave): the old spelling still works,
  // with a warning, and is in no help.
  const Result now = run_nudge("demo --duration 0.5");
  const Result old = run_nudge("demo --seconds 0.5");
  ASSERT_EQ(now.exit_code, 0) << now.err;
  EXPECT_EQ(old.exit_code, 0);
  EXPECT_EQ(old.out, now.out);
  EXPECT_EQ(old.err, "nudge demo: warning: --seconds is deprecated; use --duration\n");
  for (const auto& [c, help] : helps()) EXPECT_THAT(help, Not(HasSubstr("--seconds"))) << c;
  // The old spelling goes through the new one's check; bounds are printed as numbers.
  const Result far = run_nudge("demo --seconds 700");
  EXPECT_EQ(far.exit_code, 2);
  EXPECT_THAT(far.err, HasSubstr("nudge demo: error: --duration: Value 700 not in range 0 to 600"));
}

// The backends the devices library knows, from its own error message for an unknown name.
std::vector<std::string> library_backends() {
  try {
    (void)nudge::devices::make_master_device("no-such-device");
  } catch (const std::invalid_argument& e) {
    std::smatch m;
    const std::string what = e.what();
    if (std::regex_search(what, m, std::regex("known: ([^)]*)\\)"))) {
      std::vector<std::string> v;
      std::istringstream s(m[1].str());
      for (std::string n; std::getline(s, n, ',');) v.push_back(n.substr(n.find_first_not_of(' ')));
      return v;
    }
  }
  return {};
}

TEST(CliConventions, DeviceOptionsListEveryBackend) {
  const std::vector<std::string> known = library_backends();
  ASSERT_FALSE(known.empty());
  EXPECT_EQ(nudge::app::master_device_names(), known) << "apps/nudge/command.hpp and the devices library disagree";
  for (const auto& name : known) EXPECT_NO_THROW({
      try {
        (void)nudge::devices::make_master_device(name);
      } catch (const std::runtime_error&) {  // known but not built here: fine
      }
    }) << name;
  int with_device = 0;
  for (const auto& [c, help] : helps())
    for (const auto& e : option_entries(help)) {
      if (std::find(e.names.begin(), e.names.end(), "--device") == e.names.end()) continue;
      ++with_device;
      for (const auto& name : known) EXPECT_THAT(e.line, HasSubstr(name)) << "nudge " << c << " --device";
    }
  EXPECT_GE(with_device, 2) << "loop, console, master have --device";
}

TEST(CliConventions, VersionNamesTheCommit) {
  const Result r = run_nudge("--version");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_TRUE(std::regex_search(r.out, std::regex("^nudge [0-9]+\\.[0-9]+\\.[0-9]+"))) << r.out;
  const Result head = run_shell("git -C '" NUDGE_SOURCE_DIR "' rev-parse HEAD");
  if (head.exit_code != 0) GTEST_SKIP() << "not a git checkout";
  EXPECT_THAT(r.out, HasSubstr("(git " + head.out.substr(0, 12))) << "a stale build? " << r.out;
}

TEST(CliConventions, LogsGoToStderrWithoutColourUnderNoColor) {
  // -v logs a debug line. On a pipe: on stderr, never on stdout, no escape codes.
  const Result piped = run_nudge("completion -v");
  ASSERT_EQ(piped.exit_code, 0);
  EXPECT_THAT(piped.err, HasSubstr("nudge completion: debug: "));
  EXPECT_THAT(piped.out, Not(HasSubstr("debug")));
  EXPECT_THAT(piped.err, Not(HasSubstr("\x1b[")));
  // On a terminal (util-linux script gives one): coloured, unless NO_COLOR is set.
  if (run_shell("command -v script").exit_code != 0) GTEST_SKIP() << "no script(1)";
  const std::string cmd = std::string("'") + NUDGE_BINARY + "' completion -v >/dev/null";
  const Result tty = run_shell("script -qec \"" + cmd + "\" /dev/null");
  EXPECT_THAT(tty.out, HasSubstr("\x1b[")) << tty.out;
  const Result no_color = run_shell("NO_COLOR=1 script -qec \"" + cmd + "\" /dev/null");
  EXPECT_THAT(no_color.out, HasSubstr("debug"));
  EXPECT_THAT(no_color.out, Not(HasSubstr("\x1b[")));
  // -q: no info or debug lines.
  const Result q = run_nudge("completion -q");
  EXPECT_EQ(q.err, "");
}

TEST(CliConventions, ManPagesAndCompletionForEveryCommand) {
  namespace fs = std::filesystem;
  const fs::path docs = NUDGE_CLI_DOCS_DIR;
  if (NUDGE_HAVE_HELP2MAN) {
    EXPECT_TRUE(fs::exists(docs / "man1" / "nudge.1.gz"));
    for (const auto& c : commands())
      EXPECT_TRUE(fs::exists(docs / "man1" / ("nudge-" + c + ".1.gz"))) << c;
  }
  const fs::path completion = docs / "completion" / "nudge";
  ASSERT_TRUE(fs::exists(completion));
  // COMP_WORDS as bash would split the line; the completion function answers in COMPREPLY.
  // All queries in one bash run: the answers come back separated by a marker line.
  std::vector<std::string> queries{"nudge ''", "nudge st", "nudge study --sub", "nudge study --order ''"};
  std::vector<std::pair<std::string, std::string>> option_queries;  // (command, option)
  for (const auto& [c, help] : helps())
    for (const auto& e : option_entries(help))
      for (const auto& n : e.names)
        if (n.rfind("--", 0) == 0) {
          option_queries.emplace_back(c, n);
          queries.push_back("nudge " + c + " " + n);
        }
  std::string script = "source '" + completion.string() + "'\n";
  for (const auto& q : queries)
    script += "COMP_WORDS=(" + q + "); COMP_CWORD=$((${#COMP_WORDS[@]} - 1)); COMPREPLY=(); _nudge; "
              "printf '%s\\n' \"${COMPREPLY[@]}\"; echo '@@'\n";
  const std::string path = temp_path("complete.sh");
  std::ofstream(path) << script;
  const Result r = run_shell("bash '" + path + "'");
  std::remove(path.c_str());
  std::vector<std::string> answers(1);
  for (const auto& line : lines_of(r.out)) {
    if (line == "@@") answers.emplace_back();
    else answers.back() += line + "\n";
  }
  ASSERT_EQ(answers.size(), queries.size() + 1) << r.err;
  for (const auto& c : commands()) EXPECT_THAT(answers[0], HasSubstr(c + "\n")) << c;
  EXPECT_EQ(answers[1], "study\n");
  EXPECT_THAT(answers[2], HasSubstr("--subjects"));
  EXPECT_THAT(answers[3], HasSubstr("randomized"));
  // Every option of every command completes.
  for (std::size_t i = 0; i < option_queries.size(); ++i)
    EXPECT_THAT(answers[4 + i], HasSubstr(option_queries[i].second + "\n")) << "nudge " << option_queries[i].first;
}

}  // namespace

// --robot on the commands that run the scene: a URDF arm in a trial and a 4-subject study,
// the folder's record of it, and a resume with another arm refused.
// Every command that runs the scene takes the arm the same way, and checks it before it
// starts anything (network, loop, server).
TEST(CliRobot, EveryCommandThatRunsTheSceneTakesTheArm) {
  for (const char* cmd : {"trial", "study", "loop", "slave", "master", "console", "demo"}) {
    const Result help = run_nudge(std::string(cmd) + " --help");
    EXPECT_THAT(help.out, ::testing::HasSubstr("--robot")) << cmd;
    const std::string required = std::string(cmd) == "trial" ? " --condition S+PV" : "";
    const Result usage = run_nudge(std::string(cmd) + required + " --base base_link");
    EXPECT_EQ(usage.exit_code, 2) << cmd << ": " << usage.err;
    EXPECT_THAT(usage.err, ::testing::HasSubstr("--base and --tip need --robot FILE.urdf")) << cmd;
  }
  const std::string panda = std::string(NUDGE_SOURCE_DIR) + "/robots/panda.urdf";
  const Result demo = run_nudge("demo --duration 0.5 --robot '" + panda + "' --base panda_link0 --tip panda_link8");
  EXPECT_EQ(demo.exit_code, 0) << demo.err;
  EXPECT_THAT(demo.out, ::testing::HasSubstr("S+PV, panda,"));

  // Smoke: the real-time loop and the console run the 1 kHz loop with the UR5.
  const std::string ur5 = " --robot '" + std::string(NUDGE_SOURCE_DIR) + "/robots/ur5_robot.urdf' --base base_link --tip tool0";
  const std::filesystem::path json = std::filesystem::temp_directory_path() / ("nudge_cli_loop_" + std::to_string(::getpid()) + ".json");
  const Result loop = run_nudge("loop --device sim --duration 0.5 --json '" + json.string() + "'" + ur5);
  ASSERT_EQ(loop.exit_code, 0) << loop.err;
  std::ifstream jf(json);
  const std::string report((std::istreambuf_iterator<char>(jf)), std::istreambuf_iterator<char>());
  EXPECT_THAT(report, ::testing::HasSubstr("\"spec\": \"ur5_robot.urdf (base_link -> tool0)\""));
  std::filesystem::remove(json);
  const Result console = run_nudge("console --duration 0.5 --port 0 --no-token" + ur5);
  EXPECT_EQ(console.exit_code, 0) << console.err;
  EXPECT_THAT(console.out, ::testing::HasSubstr("arm ur5_robot.urdf (base_link -> tool0)"));
  EXPECT_THAT(console.out, ::testing::HasSubstr("loop ticks"));
}

TEST(CliRobot, TrialAndStudyRunAUrdfArm) {
  const std::string ur5 = std::string(NUDGE_SOURCE_DIR) + "/robots/ur5_robot.urdf";
  const Result t = run_nudge("trial --condition S+VV --mean-subject --robot '" + ur5 + "' --base base_link --tip tool0");
  EXPECT_EQ(t.exit_code, 0) << t.err;
  EXPECT_THAT(t.out, ::testing::HasSubstr("\"success\": true"));
  const Result usage = run_nudge("trial --condition S+VV --robot '" + ur5 + "'");
  EXPECT_EQ(usage.exit_code, 2) << usage.err;
  EXPECT_THAT(usage.err, ::testing::HasSubstr("needs --base and --tip"));

  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("nudge_cli_robot_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  const std::string study = "study --subjects 4 --repetitions 1 --no-logs --no-report --threads 2 --out '" + dir.string() + "'";
  const Result s = run_nudge(study + " --robot '" + ur5 + "' --base base_link --tip tool0");
  ASSERT_EQ(s.exit_code, 0) << s.err;
  EXPECT_TRUE(std::filesystem::exists(dir / "stats.json"));
  std::ifstream pj(dir / "protocol.json");
  const std::string protocol((std::istreambuf_iterator<char>(pj)), std::istreambuf_iterator<char>());
  EXPECT_THAT(protocol, ::testing::HasSubstr("\"urdf\": \"ur5_robot.urdf\""));
  EXPECT_THAT(protocol, ::testing::HasSubstr("\"fnv1a64\""));
  const Result other = run_nudge(study + " --resume");  // the built-in Viper this time
  EXPECT_EQ(other.exit_code, 1);
  EXPECT_THAT(other.err, ::testing::HasSubstr("another robot"));
  std::filesystem::remove_all(dir);
}

// robot.place_object: auto in the configuration carries over to the arm --robot names: a block
// out of the UR5's reach is moved within it, the trial succeeds, the study records where.
TEST(CliRobot, PlaceObjectAutoCarriesOverToTheArmOfTheCommandLine) {
  const std::string ur5 = std::string(NUDGE_SOURCE_DIR) + "/robots/ur5_robot.urdf";
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("nudge_cli_place_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string arm = " --robot '" + ur5 + "' --base base_link --tip tool0";
  std::ofstream(dir / "far.yaml") << "scene: {object: {x_m: 1.15, y_m: 1.1}}\n";
  std::ofstream(dir / "auto.yaml") << "robot: {place_object: auto}\nscene: {object: {x_m: 1.15, y_m: 1.1}}\n";
  const Result given = run_nudge("trial --condition S+VV --mean-subject --config '" + (dir / "far.yaml").string() + "'" + arm);
  EXPECT_EQ(given.exit_code, 2) << given.err;  // the arm the options name cannot run this scene
  EXPECT_THAT(given.err, ::testing::HasSubstr("place_object: auto"));  // the error says the way out
  const Result t = run_nudge("trial --condition S+VV --mean-subject --config '" + (dir / "auto.yaml").string() + "'" + arm);
  EXPECT_EQ(t.exit_code, 0) << t.err;
  EXPECT_THAT(t.out, ::testing::HasSubstr("\"success\": true"));
  const Result s = run_nudge("study --subjects 3 --repetitions 1 --no-logs --no-report --threads 2 --config '" +
                             (dir / "auto.yaml").string() + "' --out '" + (dir / "study").string() + "'" + arm);
  ASSERT_EQ(s.exit_code, 0) << s.err;
  std::ifstream pj(dir / "study" / "protocol.json");
  const std::string protocol((std::istreambuf_iterator<char>(pj)), std::istreambuf_iterator<char>());
  EXPECT_THAT(protocol, ::testing::HasSubstr("\"object_placed_xy_m\""));
  std::filesystem::remove_all(dir);
}

// The ros2 backend's options reach it from the command line of the loop (and slave, console:
// the same slave_args.hpp): a topic it waits on, a joint list of the wrong length.
TEST(CliRos2, TheBackendsOptionsReachIt) {
  const Result help = run_nudge("loop --help");
  if (help.out.find("--ros2-controller") == std::string::npos) GTEST_SKIP() << "built without the ros2 backend";
  for (const char* cmd : {"slave", "console"}) EXPECT_THAT(run_nudge(std::string(cmd) + " --help").out, ::testing::HasSubstr("--ros2-joint-states"));
  const std::string base = "loop --slave ros2 --ros2-iface lo --ros2-connect-timeout 0.3 --duration 1";
  const Result wait = run_nudge(base + " --ros2-joint-states /arm_ns_" + std::to_string(::getpid()) + "/joint_states");
  EXPECT_EQ(wait.exit_code, 1);
  EXPECT_THAT(wait.err, ::testing::HasSubstr("/joint_states within 0.3"));
  EXPECT_THAT(wait.err, ::testing::HasSubstr("/arm_ns_"));
  const Result joints = run_nudge(base + " --ros2-joints a,b");
  EXPECT_EQ(joints.exit_code, 1);
  EXPECT_THAT(joints.err, ::testing::HasSubstr("2 joint names for a model of 6 joints"));
}

// The ros2 object source's options reach it from `nudge loop`: the topic it waits on, an
// unknown key, the tracker options without --object-source ros2.
TEST(CliRos2, TheObjectSourcesOptionsReachIt) {
  const Result help = run_nudge("loop --help");
  if (help.out.find("--ros2-object-topic") == std::string::npos) GTEST_SKIP() << "built without the ros2 module";
  const std::string base = "loop --duration 1 --object-source ros2 --object-option interface=lo";
  const Result wait = run_nudge(base + " --object-option connect_timeout_s=0.3 --ros2-object-topic /obj_ns_" +
                                std::to_string(::getpid()) + "/pose");
  EXPECT_EQ(wait.exit_code, 1);
  EXPECT_THAT(wait.err, ::testing::HasSubstr("no usable geometry_msgs/PoseStamped on /obj_ns_"));
  EXPECT_THAT(wait.err, ::testing::HasSubstr("within 0.3"));
  const Result unknown = run_nudge(base + " --object-option stale_ms=5");
  EXPECT_EQ(unknown.exit_code, 1);
  EXPECT_THAT(unknown.err, ::testing::HasSubstr("unknown option 'stale_ms' for object source 'ros2'"));
  const Result malformed = run_nudge(base + " --object-option stale_after_s");
  EXPECT_EQ(malformed.exit_code, 1);
  EXPECT_THAT(malformed.err, ::testing::HasSubstr("--object-option 'stale_after_s': expected KEY=VALUE"));
  const Result alone = run_nudge("loop --duration 1 --ros2-object-frame world");
  EXPECT_EQ(alone.exit_code, 1);
  EXPECT_THAT(alone.err, ::testing::HasSubstr("need --object-source ros2"));
  const Result bad = run_nudge("loop --duration 1 --object-source vicon");
  EXPECT_EQ(bad.exit_code, 2);  // a usage error: not one of the choices
}
