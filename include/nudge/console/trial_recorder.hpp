#pragma once
// The console's trial recorder: while a trial or training run is recorded, it drains the
// 1 kHz loop's log into the run's CSV (one row per tick: t, loop mode, q, q̇ command,
// master x, H(q), gripper, TCP position), feeds the trial metrics (TrialMeter) and detects
// the end of a trial: the block lifted lift_height_m and held for scene.lift_hold_s
// (sim::LiftDetector, as the virtual trials); the metrics end at lift-off.
// Server thread only.
#include <functional>
#include <filesystem>
#include <string>

#include "nudge/console/trial_meter.hpp"
#include "nudge/model/model.hpp"
#include "nudge/runtime/loop.hpp"
#include "nudge/sim/scene.hpp"

namespace nudge::console {

class TrialRecorder {
 public:
  TrialRecorder(const sim::Scene& scene, const model::Model& model);

  // Starts recording into log `name` (a file name under the study's logs/).
  void begin(const std::string& name);
  // Stops recording; with keep and a folder, writes the log there (errors are logged).
  void end(bool keep, const std::filesystem::path& logs_dir);
  bool recording() const noexcept { return recording_; }
  const std::string& log_name() const noexcept { return log_name_; }
  const TrialMeter& meter() const noexcept { return meter_; }

  // Drains the loop's log (always: the loop's ring must not fill). in_trial: a recorded
  // trial is running, so lift-off and the hold are watched on the snapshot. Returns true
  // when the trial is complete (block held): then `result` holds the metrics at lift-off.
  // sink (if set) gets every record drained, recording or not, before the trial's use of it.
  using RecordSink = std::function<void(const runtime::LogRecord&)>;
  bool poll(const runtime::LoopSnapshot& snap, bool in_trial, runtime::ControlLoop& loop, TrialMetricsResult& result,
            const RecordSink& sink = {});

 private:
  model::Model model_;
  model::Data fk_;
  TrialMeter meter_;
  TrialMeter meter_at_lift_;  // the metrics as they were at lift-off (used once the hold is complete)
  sim::LiftDetector lift_;
  bool recording_ = false, lifted_ = false;
  std::string log_name_, log_buf_;
};

}  // namespace nudge::console
