// `nudge power`: the probability of detecting each of the paper's effects against the number of
// subjects (a sweep over `subjects`, docs/sweep.md).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <sstream>

#include "command.hpp"
#include "seed.hpp"
#include "sweep_cli.hpp"
#include "nudge/sweep/table.hpp"

namespace {

namespace sw = nudge::sweep;

struct Options {
  nudge::app::SweepRunArgs run;
  std::string subjects = "6:30:4";
  int replicates = 100;
  std::uint64_t seed = 1;
  int repetitions = 2;
  std::string order = "blocked", slave = "kinematic", config;
  double alpha = 0.05;
  double synthetic_dz = NAN;
};

// "6:30:4" (from:to:step) or "6,10,20".
std::string subjects_yaml(const std::string& text) {
  auto bad = [&] {
    return std::runtime_error("--subject-counts: '" + text + "' is not FROM:TO:STEP (6:30:4) nor a list (6,10,20)");
  };
  if (text.find(':') != std::string::npos) {
    std::stringstream ss(text);
    std::vector<int> v;
    for (std::string p; std::getline(ss, p, ':');) {
      try {
        std::size_t used = 0;
        v.push_back(std::stoi(p, &used));
        if (used != p.size()) throw bad();
      } catch (const std::invalid_argument&) {
        throw bad();
      }
    }
    if (v.size() != 3) throw bad();
    return "{from: " + std::to_string(v[0]) + ", to: " + std::to_string(v[1]) + ", step: " + std::to_string(v[2]) + "}";
  }
  return "[" + text + "]";
}

int run(const Options& o) {
  if (o.run.out.empty()) throw std::runtime_error("--out DIR is required");
  const bool synthetic = std::isfinite(o.synthetic_dz);
  std::ostringstream spec;
  spec << "# nudge power: power against the number of subjects (docs/sweep.md)\n"
       << "name: power\n"
       << "kind: " << (synthetic ? "synthetic" : "virtual") << "\n";
  if (!synthetic) {
    spec << "study: {repetitions: " << o.repetitions << ", order: " << o.order << ", slave: " << o.slave << "}\n";
    if (!o.config.empty()) spec << "config: " << std::filesystem::absolute(o.config).string() << "\n";
  } else {
    spec << "synthetic: {dz: {time.involvement: " << o.synthetic_dz << "}}\n";
  }
  spec << "factors:\n  subjects: " << subjects_yaml(o.subjects) << "\n"
       << "replicates: " << o.replicates << "\nseed: " << o.seed << "\nalpha: " << o.alpha << "\n";
  const std::filesystem::path origin = std::filesystem::path(o.run.out) / "spec.yaml";
  const sw::Spec s = sw::parse_spec(spec.str(), origin.string() + " (from nudge power)", std::filesystem::current_path());
  const sw::SweepPlan plan = sw::make_plan(s);
  nudge::app::SweepRunArgs a = o.run;
  a.command_line = nudge::app::own_command_line();
  const int rc = nudge::app::run_planned(s, plan, a);
  if (rc != 0 || a.slurm) return rc;
  // The power table: the paper's direction, with its Wilson 95 % interval.
  const sw::Analysis an = sw::analyze_folder(o.run.out);
  std::printf("\npower at alpha = %g (p < alpha in the paper's direction; 95%% interval over %d replicates)\n", o.alpha,
              o.replicates);
  std::map<std::string, std::string> lines;
  std::printf("%-50s", "effect \\ subjects");
  for (const sw::PointPlan& p : plan.points) std::printf("%20s", p.labels[0].c_str());
  std::printf("\n");
  for (const sw::PaperEffect& e : sw::paper_effects()) {
    if (synthetic && e.id == "likert.friedman") continue;
    std::printf("%-50s", e.label.c_str());
    for (const sw::PowerRow& r : an.power)
      if (r.effect == e.id) {
        char cell[64];
        std::snprintf(cell, sizeof cell, "%.2f [%.2f,%.2f]", r.power_dir, r.ci_dir.lo, r.ci_dir.hi);
        std::printf("%20s", cell);
      }
    std::printf("\n");
    if (synthetic && e.id == "time.involvement") {
      std::printf("%-50s", "  analytic (paired t test)");
      for (const sw::PowerRow& r : an.power)
        if (r.effect == e.id) std::printf("%20.2f", r.analytic);
      std::printf("\n");
    }
  }
  return 0;
}

nudge::app::Registrar reg{
    "power", "Power to detect each of the paper's effects against the number of subjects (a sweep)",
    [](CLI::App& sub) -> nudge::app::Runner {
      auto o = std::make_shared<Options>();
      sub.add_option("--out", o->run.out, "Sweep folder")->required();
      sub.add_option("--subject-counts", o->subjects, "Numbers of subjects: FROM:TO:STEP or a list N1,N2,...")->capture_default_str();
      sub.add_option("--replicates", o->replicates, "Studies per number of subjects")
          ->check(CLI::Range(2, 100000))
          ->capture_default_str();
      sub.add_option("--seed", o->seed, "Sweep seed")->check(nudge::app::seed_validator());
      sub.add_option("--repetitions", o->repetitions, "Repetitions per condition")->check(CLI::Range(1, 100));
      sub.add_option("--order", o->order, "blocked or randomized")->check(CLI::IsMember({"blocked", "randomized"}));
      sub.add_option("--slave", o->slave, "kinematic or mujoco")->check(CLI::IsMember({"kinematic", "mujoco"}));
      sub.add_option("--config", o->config, "YAML configuration (docs/configuration.md)")->check(CLI::ExistingFile);
      sub.add_option("--alpha", o->alpha, "Significance level")->check(CLI::Range(1e-6, 0.5));
      sub.add_option("--synthetic-dz", o->synthetic_dz,
                     "Instead of virtual subjects: a synthetic population whose completion-time involvement effect "
                     "has this standardised size (checks the power against the paired t test)")
          ->check(CLI::Range(-20.0, 20.0));
      nudge::app::add_run_options(sub, o->run);
      return [o] { return run(*o); };
    }};

}  // namespace
