// `nudge trial`: one simulated trial of the paper's experiment (Sect. III-B).
//
//   nudge trial --condition S+VV --subject-seed 3 --out DIR [--config FILE]
//               [--slave kinematic|mujoco] [--trial-seed N] [--mean-subject] [--no-log]
//               [--record FILE.mcap [--record-compression zstd|lz4|none]]
//
// Prints the trial's metrics as JSON on stdout and writes, atomically,
//   DIR/trial_<cond>_s<seed>_t<trial>.csv          the 1 kHz time series (docs/trials.md)
//   DIR/trial_<cond>_s<seed>_t<trial>_summary.csv  one summary row with a header
// --record: every simulated tick as the ROS 2 messages of `nudge loop --record` plus the
// trial's own two (docs/recording.md, "Recording a simulated trial"). The trial buffers its
// rows at every tick as it does for the log (the tick itself does nothing more); after it,
// this thread turns each row into a TickRecord and pushes it into the recorder, waiting when
// its ring is full (back-pressure: a simulation can wait, so no tick is ever dropped).
// Exit codes: 0 success (block lifted), 3 trial failed (time limit), 1 error, 2 bad config.
#include <charconv>
#include <cstdint>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "command.hpp"
#include "nudge/config/reader.hpp"
#include "nudge/sim/trial.hpp"
#include "nudge/slaves/slaves.hpp"
#include "nudge/study/mcap_export.hpp"
#include "record_args.hpp"
#include "robot_args.hpp"
#include "seed.hpp"

namespace {

struct Options {
  std::string condition = "S+PV";
  std::uint64_t subject_seed = 1, trial_seed = 0;
  std::string out, config, slave = "kinematic";
  nudge::app::RobotArgs robot;
  nudge::app::RecordArgs record;
  bool mean_subject = false, no_log = false;
};

std::string file_label(const std::string& cond) {
  std::string s;
  for (char c : cond) s += c == '+' ? '_' : c;
  return s;
}

}  // namespace

static nudge::app::Registrar reg{"trial", "run one simulated trial (virtual subject, one condition)", [](CLI::App& sub) {
  auto o = std::make_shared<Options>();
  sub.add_option("--condition", o->condition, "S+PV, S+VV, T+PV or T+VV")->required();
  sub.add_option("--subject-seed", o->subject_seed, "draws the virtual subject from the population")
      ->check(nudge::app::seed_validator());
  sub.add_option("--trial-seed", o->trial_seed, "seeds the trial's noise (perception, motor, camera)")
      ->check(nudge::app::seed_validator());
  sub.add_option("--out", o->out, "output folder for the log and summary (created)");
  sub.add_option("--config", o->config, "YAML file (sections control, scene, operator, master, trial)");
  sub.add_option("--slave", o->slave, "kinematic or mujoco")->check(CLI::IsMember({"kinematic", "mujoco"}));
  nudge::app::add_robot_options(sub, o->robot);
  sub.add_flag("--mean-subject", o->mean_subject, "use the population-mean subject instead of a drawn one");
  sub.add_flag("--no-log", o->no_log, "do not write the time series");
  nudge::app::add_record_options(sub, o->record);
  return [o]() -> int {
    using namespace nudge;
    sim::TrialConfig cfg;
    control::Condition cond;
    try {
      cond = control::parse_condition(o->condition);
      cfg = o->config.empty() ? sim::default_trial_config() : sim::load_trial_config(o->config);
      app::apply_robot(o->robot, cfg.scene);
    } catch (const app::UsageError&) {
      throw;
    } catch (const std::exception& e) {
      std::cerr << "nudge trial: error: " << e.what() << "\n";
      return 2;
    }
    try {
      slaves::SlaveSetup setup = slaves::make_slave(o->slave, sim::scene_robot(cfg.scene), cfg.scene);
      sim::Subject subject = o->mean_subject ? sim::default_subject() : sim::draw_subject(cfg.population, o->subject_seed);
      subject.seed = o->subject_seed;
      const bool write = !o->out.empty();
      const bool write_log = write && !o->no_log && cfg.trial.log_enabled;
      sim::TrialLog log;
      // Opened before the trial runs: a bad path fails here. Simulated time from the trial's
      // start for log times and stamps (as `nudge export --mcap` gives a study's trials).
      std::optional<app::LoopRecording> recording;
      if (!o->record.path.empty()) {
        const model::Model robot = sim::scene_robot(cfg.scene);
        recording.emplace(o->record, robot, study::trial_log_channel_options(), 0, study::trial_channel_metadata());
        if (cfg.trial.log_decimation != 1 && write_log)
          app::print_warning("--record needs every tick: the log is written at 1 kHz (trial.log_decimation " +
                             std::to_string(cfg.trial.log_decimation) + " ignored)");
        cfg.trial.log_decimation = 1;
      }
      cfg.trial.log_enabled = write_log || recording.has_value();
      const sim::TrialResult r = sim::run_trial(cfg, cond, subject, *setup.slave,
                                                cfg.trial.log_enabled ? &log : nullptr, o->trial_seed,
                                                setup.extra_cost.get());
      if (recording) {
        mcap::TickRecord tick;
        for (const sim::LogRow& row : log.rows) {
          study::fill_from_trial_row(row, log.nq, cfg.control.common.dt_s, tick);
          if (!recording->push_waiting(tick)) break;  // failed: finish() says why
        }
        recording->finish();
      }
      if (write) {
        std::filesystem::create_directories(o->out);
        const std::string stem = o->out + "/trial_" + file_label(r.condition) + "_s" + std::to_string(o->subject_seed) +
                                 "_t" + std::to_string(o->trial_seed);
        if (write_log) sim::write_log_csv(stem + ".csv", log);
        sim::write_summary_csv(stem + "_summary.csv", r);
      }
      std::cout << sim::result_json(r) << "\n";
      if (recording) {
        recording->print(std::cerr);  // stdout is the result's JSON
        if (!recording->error().empty()) throw std::runtime_error(recording->error());
      }
      return r.success ? 0 : 3;
    } catch (const std::exception& e) {
      std::cerr << "nudge trial: error: " << e.what() << "\n";
      return 1;
    }
  };
}};
