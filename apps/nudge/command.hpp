#pragma once
// Registry of `nudge` subcommands. Each cmd_*.cpp defines one static Registrar:
//
//   static nudge::app::Registrar reg{"name", "one-line help", [](CLI::App& sub) {
//     auto opts = std::make_shared<Options>();
//     sub.add_option(...);
//     return [opts]() -> int { ...; return 0; };   // runs when the subcommand is chosen
//   }};
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <string>
#include <vector>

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
      "FINITE");
  for (CLI::Option* o : sub.get_options())
    if (o->get_type_name().find("FLOAT") != std::string::npos) o->check(finite);
}

}  // namespace nudge::app
