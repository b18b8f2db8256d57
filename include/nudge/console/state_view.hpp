#pragma once
// What the browser shows: the `state` message (robot, block, operator directions n_i, λ,
// cues, H(q), joint-limit proximity, master, loop mode, trial and study) built from a loop
// snapshot, and the `scene` message sent once per connection. Server thread only.
#include <cstdint>
#include <memory>
#include <string>

#include "nudge/console/study.hpp"
#include "nudge/console/trial_meter.hpp"
#include "nudge/control/condition.hpp"
#include "nudge/control/cost.hpp"
#include "nudge/model/model.hpp"
#include "nudge/runtime/loop.hpp"
#include "nudge/sim/scene.hpp"

namespace nudge::console {

struct ViewOptions {
  control::ControlSettings control;
  sim::Scene scene;
  // Browser handle: full key deflection = this handle displacement (PV) or rate (VV).
  double range_m = 0.06, range_rad = 0.35;
  double rate_m_s = 0.12, rate_rad_s = 0.5;
};

// What the state shows besides the snapshot.
struct ViewInputs {
  const StudySession* study = nullptr;  // null: free operation
  const TrialMeter* meter = nullptr;
  bool recording = false;
  const control::CostTerm* extra_cost = nullptr;  // evaluated for the view
  std::string error;                              // the last refused study action
  std::uint64_t stopped_by = 0;                   // client that pressed stop (0: none)
};

class StateView {
 public:
  StateView(ViewOptions options, model::Model model);
  // The task of condition c is evaluated for the view's n_i (the controller's own is inside
  // the loop).
  void set_condition(const control::Condition& c);
  const control::Condition& condition() const noexcept { return cond_; }

  // The state JSON of snapshot s (numbered by an internal counter).
  std::string state_json(const runtime::LoopSnapshot& s, const ViewInputs& in);
  // The scene JSON (table, block, gripper, conditions).
  std::string scene_json(std::string_view slave_name, bool extra_cost, bool extra_cost_in_loop, int repetitions) const;

 private:
  ViewOptions opt_;
  model::Model model_;
  model::Data fk_;
  control::Condition cond_;
  std::unique_ptr<control::PrimaryTask> task_;
  std::uint64_t seq_ = 0;
};

}  // namespace nudge::console
