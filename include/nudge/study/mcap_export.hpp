#pragma once
// Simulated trials as MCAP (docs/recording.md, "Trials and studies"): the rows of a trial's
// log (sim::LogRow, in memory from sim::run_trial or read back from a study's logs/*.csv)
// become mcap::TickRecords and the ROS 2 channels of `nudge loop --record`, plus the
// trial's own two (/nudge/operator/hand_wrench, /nudge/trial). What the log does not carry
// is marked as such, never made up: JointState.velocity empty (the log has no measured joint
// velocity), the object's orientation NaN (the log has its position only), the guidance
// fields listed by trial_log_channel_options() NaN.
//
//   nudge export --mcap STUDY_DIR [--out DIR]    export_study_mcap: one file per trial log
//   nudge trial ... --record FILE.mcap           fill_from_trial_row + the mcap::Recorder
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "nudge/mcap/recorder.hpp"
#include "nudge/mcap/ros2_channels.hpp"
#include "nudge/model/model.hpp"
#include "nudge/sim/trial.hpp"

namespace nudge::study {

// One log row as a tick: tick = round(t / dt_s), t_ns = t in ns (simulated time from the
// trial's start), period dt_s; q and the commanded joint velocities of nq joints; the
// master's x (pose by mcap::master_pose), xd, the cue wrench sent, the hand's wrench; λ,
// cues, H(q), distance, opening, tool pose, object position (orientation NaN), the close
// command, grasp and clutch flags, the operator phase and event, the task error. Fields the
// row lacks are left as in `out`. Allocation-free.
void fill_from_trial_row(const sim::LogRow& row, int nq, double dt_s, mcap::TickRecord& out) noexcept;

// The channel options for trial rows: joint_velocity false, trial true, and the guidance
// fields a trial log lacks (operator_dof, mode, step_result, slave_status, task_status,
// guard_flags, gripper_closed, table_contact, compute_s) unavailable. Energies are 0: a
// simulated trial has no network port.
mcap::Ros2ChannelOptions trial_log_channel_options();
// /nudge/trial's metadata: "phases" and "events", the names of sim::OperatorPhase and
// sim::TrialEvent by value, comma-separated (kEvNone, "" in the log, as "none").
std::map<std::string, std::string> trial_channel_metadata();
// The robot's joint names (joint<i> for an unnamed one), as `nudge loop --record` gives them.
std::vector<std::string> joint_names(const model::Model& robot);

struct McapExportOptions {
  std::filesystem::path out_dir;  // empty: STUDY_DIR/mcap
  mcap::Compression compression = mcap::Compression::kZstd;
};

struct McapExportFile {
  std::filesystem::path log, mcap;
  std::uint64_t rows = 0, messages = 0, bytes = 0;
};

struct McapExportResult {
  std::filesystem::path out_dir;
  std::vector<McapExportFile> files;  // in the logs' name order
  std::vector<std::string> warnings;
};

// Every logs/<stem>.csv of a study folder to out_dir/<stem>.mcap: the channels above, a
// Metadata record "nudge_trial" (the stem, the log's path, decimation, and the trial's
// record from trials/<stem>.json when there is one), a Metadata record "nudge_study" (from
// protocol.json: seed, slave, robot, population, order, kind) and protocol.json (and
// config.yaml when there is one) as Attachments. Each file is written to a hidden temporary
// in out_dir, closed (fsync) and renamed: a failed export never leaves a partial .mcap.
// Throws std::runtime_error naming the file (and line): a missing folder, no protocol.json,
// no logs (a study run with --no-logs), a malformed or truncated log, a log whose joint
// count is not the robot's, an unwritable out_dir. Files exported before the error stay
// (each is complete). Non-RT.
McapExportResult export_study_mcap(const std::filesystem::path& study_dir, const McapExportOptions& options = {});

}  // namespace nudge::study
