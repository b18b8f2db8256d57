#include <algorithm>
#include <exception>
#include <iostream>
#include <map>

#include "command.hpp"

int main(int argc, char** argv) {
  CLI::App app{"nudge: haptic shared-control robotic telemanipulation"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "nudge 0.1.0");
  auto& specs = nudge::app::commands();
  std::sort(specs.begin(), specs.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
  std::map<CLI::App*, nudge::app::Runner> runners;
  for (auto& spec : specs) {
    CLI::App* sub = app.add_subcommand(spec.name, spec.help);
    runners[sub] = spec.setup(*sub);
    nudge::app::refuse_non_finite(*sub);
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    for (auto& [sub, run] : runners)
      if (sub->parsed()) return run();
  } catch (const std::exception& e) {
    std::cerr << "nudge: error: " << e.what() << "\n";
    return 1;
  }
  return 1;
}
