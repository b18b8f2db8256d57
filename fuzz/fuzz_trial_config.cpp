// YAML trial configuration (sim::parse_trial_config: control, scene, operator, master, trial).
// Invariants for an accepted configuration: the scene's robot, home pose and object are
// usable; every condition's Controller steps with finite output within the limits; the
// kinematic slave stays within the joint limits; a drawn subject lies inside the population
// bounds; the simulated master stays finite.
#include "fuzz_common.hpp"
#include "nudge/config/reader.hpp"
#include "nudge/control/master_dynamics.hpp"
#include "nudge/sim/kinematic_slave.hpp"
#include "nudge/sim/trial.hpp"

int nudge_fuzz_trial_config(const std::uint8_t* data, std::size_t size) {
  using namespace nudge;
  sim::TrialConfig cfg;
  try {
    cfg = sim::parse_trial_config(fuzz::as_string(data, size), "<fuzz>");
  } catch (const config::ConfigError&) {
    return 0;  // clear rejection
  }
  const model::Model robot = sim::scene_robot(cfg.scene);
  NUDGE_FUZZ_CHECK(model::within_limits(robot, cfg.scene.q_home), "accepted q_home outside the joint limits");
  NUDGE_FUZZ_CHECK(std::isfinite(cfg.control.common.dt_s) && cfg.control.common.dt_s > 0, "dt");
  const Pose obj = sim::object_rest_pose(cfg.scene);
  NUDGE_FUZZ_CHECK(obj.matrix().allFinite(), "object pose not finite");
  fuzz::check_controllers(robot, cfg.control, cfg.scene.q_home, obj, 8);

  // Slave and master under a constant command.
  sim::KinematicSlave slave(cfg.scene);
  slave.reset(cfg.scene.q_home, obj);
  control::MasterDynamics master(cfg.master);
  hw::SlaveCommand cmd;
  cmd.qd = robot.qd_max * 0.7;
  cmd.close_gripper = true;
  Wrench hand;
  hand << 5, -5, 5, 0.1, -0.1, 0.1;
  for (int k = 0; k < 50; ++k) {
    slave.step(cmd, cfg.control.common.dt_s);
    master.step(Wrench::Zero(), hand, cfg.control.common.dt_s);
    NUDGE_FUZZ_CHECK(model::within_limits(robot, slave.state().q), "kinematic slave left its joint limits");
    NUDGE_FUZZ_CHECK(master.state().x.allFinite() && master.state().xd.allFinite(), "master state not finite");
  }
  const sim::Subject subj = sim::draw_subject(cfg.population, 7);
#define NUDGE_X(name, m_, s_, l_, h_)                                                             \
  NUDGE_FUZZ_CHECK(subj.params.name >= cfg.population.name.min && subj.params.name <= cfg.population.name.max, \
                   "subject parameter " #name " outside its population bounds");
  NUDGE_SUBJECT_PARAMS(NUDGE_X)
#undef NUDGE_X
  return 0;
}

NUDGE_FUZZ_ENTRY(trial_config)
