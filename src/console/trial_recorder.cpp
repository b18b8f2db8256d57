#include "nudge/console/trial_recorder.hpp"

#include <spdlog/spdlog.h>

#include <fmt/format.h>
#include <fstream>

namespace nudge::console {

TrialRecorder::TrialRecorder(const sim::Scene& scene, const model::Model& model) : model_(model), lift_(scene) {}

void TrialRecorder::begin(const std::string& name) {
  log_name_ = name;
  log_buf_.clear();
  log_buf_ += "t_s,mode,q1,q2,q3,q4,q5,q6,qd1,qd2,qd3,qd4,qd5,qd6,xm1,xm2,xm3,xm4,xm5,xm6,cost,close_gripper,"
              "tcp_x,tcp_y,tcp_z\n";
  meter_.reset();
  lift_.reset();
  recording_ = true;
  lifted_ = false;
}

void TrialRecorder::end(bool keep, const std::filesystem::path& logs_dir) {
  if (!recording_) return;
  recording_ = false;
  if (!keep || logs_dir.empty()) return;
  const std::filesystem::path p = logs_dir / log_name_;
  std::ofstream out(p);
  out << log_buf_;
  if (!out) spdlog::error("console: cannot write trial log {}", p.string());
  log_buf_.clear();
  log_buf_.shrink_to_fit();
}

bool TrialRecorder::poll(const runtime::LoopSnapshot& snap, bool in_trial, runtime::ControlLoop& loop,
                         TrialMetricsResult& result, const RecordSink& sink) {
  // Lift detected on the snapshot: lift-off ends the metrics (a copy of the meter is taken
  // there), the trial ends once the block has been held for scene.lift_hold_s; a drop during
  // the hold discards the copy. Ticks after the end do not count.
  const double t_snap = snap.t_ns * 1e-9;
  in_trial = in_trial && recording_;
  bool lift_off_now = false, held_now = false;
  if (in_trial && !lifted_) {
    const sim::LiftDetector::State before = lift_.state();
    const sim::LiftDetector::State st = lift_.update(t_snap, snap.object_grasped, snap.base_T_object.translation().z());
    lift_off_now = before == sim::LiftDetector::State::kDown && st != sim::LiftDetector::State::kDown;
    held_now = st == sim::LiftDetector::State::kHeld;
    lifted_ = held_now;
  }
  bool snapped = false;
  loop.drain_log([&](const runtime::LogRecord& r) {
    if (sink) sink(r);
    if (!recording_) return;
    const double t = r.t_ns * 1e-9;
    if (lift_off_now && !snapped && t > t_snap) {
      meter_at_lift_ = meter_;
      snapped = true;
    }
    if (held_now && t > t_snap) return;
    if (!r.q.allFinite()) return;
    model::forward_kinematics(model_, r.q, fk_);
    const bool moving = r.qd_command.cwiseAbs().maxCoeff() > 1e-3;
    meter_.add(t, fk_.base_T_tool, moving);
    const Vec3 p = fk_.base_T_tool.translation();
    log_buf_ += fmt::format("{:.4f},{},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},"
                            "{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{},{:.5f},{:.5f},{:.5f}\n",
                            t, runtime::to_string(r.mode), r.q[0], r.q[1], r.q[2], r.q[3], r.q[4], r.q[5],
                            r.qd_command[0], r.qd_command[1], r.qd_command[2], r.qd_command[3], r.qd_command[4],
                            r.qd_command[5], r.master_x[0], r.master_x[1], r.master_x[2], r.master_x[3],
                            r.master_x[4], r.master_x[5], r.cost, r.close_gripper ? 1 : 0, p.x(), p.y(), p.z());
  });
  if (lift_off_now) {
    if (!snapped) meter_at_lift_ = meter_;
    meter_at_lift_.finish(t_snap);
  }
  if (held_now) result = meter_at_lift_.result();
  return held_now;
}

}  // namespace nudge::console
