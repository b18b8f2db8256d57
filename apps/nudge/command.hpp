#pragma once
// Registry of `nudge` subcommands. Each cmd_*.cpp defines one static Registrar:
//
//   static nudge::app::Registrar reg{"name", "one-line help", [](CLI::App& sub) {
//     auto opts = std::make_shared<Options>();
//     sub.add_option(...);
//     return [opts]() -> int { ...; return 0; };   // runs when the subcommand is chosen
//   }};
#include <CLI/CLI.hpp>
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

}  // namespace nudge::app
