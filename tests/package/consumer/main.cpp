// Runs one simulated S+VV trial through the installed headers and libraries.
#include <iostream>

#include "nudge/control/condition.hpp"
#include "nudge/sim/kinematic_slave.hpp"
#include "nudge/sim/operator.hpp"
#include "nudge/sim/trial.hpp"

int main() {
  using namespace nudge;
  const sim::TrialConfig config = sim::default_trial_config();
  sim::KinematicSlave slave(config.scene);
  const sim::Subject subject = sim::draw_subject(config.population, 3);
  const sim::TrialResult r = sim::run_trial(config, control::kPaperConditions[1], subject, slave, nullptr, 1);
  std::cout << r.condition << " success=" << r.success << " time_s=" << r.completion_time_s << "\n";
  return r.condition == "S+VV" && r.sim_time_s > 0.0 ? 0 : 1;
}
