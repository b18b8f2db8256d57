#pragma once
// Registry of `nudge` subcommands. Each cmd_*.cpp defines one static Registrar:
//
//   static nudge::app::Registrar reg{"name", "One-line help", [](CLI::App& sub) {
//     auto opts = std::make_shared<Options>();
//     sub.add_option(...);
//     return [opts]() -> int { ...; return 0; };   // runs when the subcommand is chosen
//   }};
//
// main.cpp gives every command the same conventions (checked for each command by
// tests/app/test_cli_conventions.cpp): the help formatter (every default shown, choices listed, no
// CLI11 internals), -q/--quiet and -v/--verbose (log level, read with verbosity()/quiet()),
// usage errors exit with 2 as `nudge <cmd>: error: ...` on stderr, other errors with 1,
// logs on stderr (no colour with NO_COLOR). The same option name means the same thing in
// every command: main gives --condition, --device and --config their shared check and help
// (shared_options()) unless a command declares its own check (the console's --device adds
// "browser": device_validator({"browser"})). deprecated_alias() keeps an
// old spelling of a renamed option working, hidden.
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <iostream>
#include <map>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "nudge/control/condition.hpp"
#if defined(NUDGE_HAVE_DEVICES)
#include "nudge/devices/backends.hpp"
#endif

namespace nudge::app {

using Runner = std::function<int()>;
using Setup = std::function<Runner(CLI::App&)>;

struct CommandSpec {
  std::string name, help;
  Setup setup;
};

inline std::vector<CommandSpec>& commands() {
  static std::vector<CommandSpec> list;
  return list;
}

struct Registrar {
  Registrar(std::string name, std::string help, Setup setup) {
    commands().push_back({std::move(name), std::move(help), std::move(setup)});
  }
};

// --- Conventions shared by every command (set by main.cpp) -----------------------------

// -q/--quiet: -1; default 0; each -v/--verbose adds 1. Commands print their progress and
// chatter only when !quiet(); results (JSON, tables, paths) are printed regardless.
inline int& verbosity() {
  static int v = 0;
  return v;
}
inline bool quiet() { return verbosity() < 0; }

// The subcommand being run ("study"), for messages.
inline std::string& command_name() {
  static std::string name;
  return name;
}

// "nudge <cmd>: error: <what>" / "nudge <cmd>: warning: <what>" on stderr.
inline void print_error(std::string_view what) {
  std::cerr << "nudge" << (command_name().empty() ? "" : " ") << command_name() << ": error: " << what << "\n";
}
inline void print_warning(std::string_view what) {
  std::cerr << "nudge" << (command_name().empty() ? "" : " ") << command_name() << ": warning: " << what << "\n";
}

// A wrong command line found only when the command runs (a combination of options CLI11
// cannot express): main prints it as a usage error and exits with 2.
struct UsageError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

// Exit codes of every command.
inline constexpr int kExitOk = 0;
inline constexpr int kExitError = 1;
inline constexpr int kExitUsage = 2;

// --- Option helpers ----------------------------------------------------------------------

inline std::string join(const std::vector<std::string>& v, std::string_view sep) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : std::string(sep)) + x;
  return s;
}

// Every master-device backend devices::make_master_device knows (tests/app checks this list
// against the library's), whether or not it was compiled in.
inline const std::vector<std::string>& master_device_names() {
  static const std::vector<std::string> names{"sim", "remote", "spacemouse", "gamepad", "virtuose", "dhd", "ros2"};
  return names;
}

inline bool device_built(const std::string& name) {
#if defined(NUDGE_HAVE_DEVICES)
  for (const auto& b : nudge::devices::available_backends())
    if (b == name) return true;
  return false;
#else
  return name == "sim";
#endif
}

// Help text of a --device option (its {choices}, from device_validator(), list the names):
// the backends not in this build are named.
inline std::string device_help() {
  std::vector<std::string> missing;
  for (const auto& n : master_device_names())
    if (!device_built(n)) missing.push_back(n);
  std::string s = "Master device";
  if (!missing.empty()) s += " (not in this build: " + join(missing, ", ") + ")";
  return s;
}

// --device-option KEY=VALUE (repeated) -> DeviceConfig::options. The backend's configure()
// refuses keys it does not know; here: no '=', an empty key, a key given twice. `flag` names
// the option in the messages (--object-option uses it too).
inline std::map<std::string, std::string> parse_device_options(const std::vector<std::string>& kv,
                                                               const std::string& flag = "--device-option") {
  std::map<std::string, std::string> out;
  for (const auto& s : kv) {
    const auto eq = s.find('=');
    if (eq == std::string::npos || eq == 0) throw std::invalid_argument(flag + " '" + s + "': expected KEY=VALUE");
    if (!out.emplace(s.substr(0, eq), s.substr(eq + 1)).second)
      throw std::invalid_argument(flag + ": '" + s.substr(0, eq) + "' given twice");
  }
  return out;
}

// Accepts every backend name (one not compiled in is accepted here and refused, with the
// reason, when the command creates it). `first`: names the command adds in front (the
// console's "browser").
inline CLI::Validator device_validator(const std::vector<std::string>& first = {}) {
  std::vector<std::string> all = first;
  all.insert(all.end(), master_device_names().begin(), master_device_names().end());
  return CLI::Validator(
      [all](std::string& v) -> std::string {
        for (const auto& n : all)
          if (v == n) return {};
        return "unknown master device '" + v + "' (known: " + join(all, ", ") + ")";
      },
      "{" + join(all, ",") + "}");
}

inline std::vector<std::string> condition_names() {
  std::vector<std::string> v;
  for (const auto& c : nudge::control::kPaperConditions) v.push_back(nudge::control::to_string(c));
  return v;
}

// Help text and check of a --condition option, from control::parse_condition.
inline std::string condition_help() {
  return "Condition (S: shared control, T: teleoperation; PV: position-velocity, VV: velocity-velocity coupling)";
}
inline CLI::Validator condition_validator() {
  return CLI::Validator(
      [](std::string& v) -> std::string {
        try {
          (void)nudge::control::parse_condition(v);
        } catch (const std::exception& e) {
          return e.what();
        }
        return {};
      },
      "{" + join(condition_names(), ",") + "}");
}

// The shared meaning of a few option names, applied by main after each command's setup to an
// option of that name that has no check of its own: --condition (a condition, from
// control::parse_condition), --device (a master device: every backend listed), --config (an
// existing YAML file).
inline void shared_options(CLI::App& sub) {
  const auto unchecked = [&](const char* name) -> CLI::Option* {
    CLI::Option* o = sub.get_option_no_throw(name);
    // get_type_name() is "TYPE" plus ":description" per check.
    return o && o->get_type_name().find(':') == std::string::npos ? o : nullptr;
  };
  if (auto* o = unchecked("--condition")) o->check(condition_validator())->description(condition_help());
  if (auto* o = unchecked("--device")) o->check(device_validator())->description(device_help());
  if (auto* o = unchecked("--config")) o->check(CLI::ExistingFile);
}

// `old_name` (e.g. "--seconds") as a hidden, deprecated spelling of `current`: the value goes
// through `current`'s checks into its variable, with a warning on stderr.
inline CLI::Option* deprecated_alias(CLI::App& sub, const std::string& old_name, CLI::Option* current) {
  auto* alias = sub.add_option(
      old_name,
      [current, old_name, command = sub.get_name()](const CLI::results_t& r) {
        std::cerr << "nudge " << command << ": warning: " << old_name << " is deprecated; use " << current->get_name()
                  << "\n";
        current->clear();
        for (const auto& s : r) current->add_result(s);
        current->run_callback();
        return true;
      },
      "Deprecated: " + current->get_name());
  alias->group("");  // hidden from help, man pages and completion
  alias->type_size(current->get_type_size_min(), current->get_type_size_max());
  return alias;
}

// Every floating-point option of a subcommand refuses NaN and infinities (CLI11 itself
// parses "nan" and "inf" as numbers).
inline void refuse_non_finite(CLI::App& sub) {
  const CLI::Validator finite(
      [](std::string& v) -> std::string {
        char* end = nullptr;
        const double x = std::strtod(v.c_str(), &end);
        if (end != v.c_str() && !std::isfinite(x)) return "must be a finite number, not " + v;
        return "";
      },
      "");  // no description: help shows the plain type
  for (CLI::Option* o : sub.get_options())
    if (o->get_type_name().find("FLOAT") != std::string::npos) o->check(finite);
}

}  // namespace nudge::app
