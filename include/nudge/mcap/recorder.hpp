#pragma once
// Recording the 1 kHz loop to MCAP without touching the real-time thread's timing.
//
//   tick (RT thread)          Recorder::push(const TickRecord&)   copy into a preallocated
//                                                                 SPSC ring; no allocation,
//                                                                 lock, I/O or exception;
//                                                                 a full ring counts a drop
//   recorder thread (non-RT)  pop -> each channel's encoder (record -> message bytes)
//                             -> mcap::Writer::write_message -> chunks, index, summary
//
// The message encoding is pluggable: a RecordChannel names its topic, schema and message
// encoding and gives an encoder. The ROS 2 channels (ros2msg schemas, cdr messages) are
// encoders over the rosidl-generated types; tests use JSON channels (MCAP allows
// "jsonschema" schemas with "json" messages). Drops are never silent: push() returns
// false, dropped() counts, and close() reports them (and the ticks missing from the file:
// a gap in TickRecord::tick).
#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

#include "nudge/math/types.hpp"
#include "nudge/mcap/writer.hpp"
#include "nudge/runtime/lockfree.hpp"

namespace nudge::mcap {

// One tick of the loop, fixed size and trivially copyable (it is copied into the ring).
// Filled by the tick from its own state; units in the names; frames: base = robot base.
struct TickRecord {
  std::uint64_t tick = 0;         // loop tick counter (consecutive: a gap is a lost record)
  std::int64_t t_ns = 0;          // tick time, steady clock ns (log time = t_ns + time_offset_ns)
  std::int64_t period_ns = 0;     // since the previous tick
  std::int64_t compute_ns = 0;    // previous tick's work
  std::uint8_t mode = 0;          // runtime::LoopMode
  std::uint8_t step_result = 0;   // control::StepResult
  std::uint8_t slave_status = 0;  // hw::SlaveStatus
  std::uint8_t task_status = 0;   // control::TaskStatus
  std::uint32_t guard_flags = 0;  // control::CommandGuard flags
  std::int32_t n_joints = 0;      // valid entries of the joint arrays
  std::int32_t operator_dof = 0;
  // Slave joint state and command.
  std::array<double, kMaxDof> q_rad{};
  std::array<double, kMaxDof> qd_rad_s{};          // measured joint velocity
  std::array<double, kMaxDof> qd_command_rad_s{};  // what the slave was sent
  // Master device: handle pose (position m, orientation quaternion w x y z) and twist.
  std::array<double, 3> master_p_m{};
  std::array<double, 4> master_q_wxyz{1.0, 0.0, 0.0, 0.0};
  std::array<double, 6> master_twist{};   // [v m/s; w rad/s]
  std::array<double, 6> master_wrench{};  // what the device was sent [f N; tau Nm]
  std::array<double, 6> master_x{};       // the coupling's 6-vector input
  // Tool and object in the base frame (position m, quaternion w x y z).
  std::array<double, 3> base_p_tool_m{};
  std::array<double, 4> base_q_tool_wxyz{1.0, 0.0, 0.0, 0.0};
  std::array<double, 3> base_p_object_m{};
  std::array<double, 4> base_q_object_wxyz{1.0, 0.0, 0.0, 0.0};
  // Shared control: blending lambda and cues per task axis, the cost H(q).
  std::array<double, 6> lambda{};
  std::array<double, 6> cues{};
  double cost_H = 0.0;
  double distance_m = 0.0;
  double gripper_opening_m = 0.0;
  // Time-domain passivity (net::PortEnergy), per axis, joules.
  std::array<double, 6> energy_in_J{};
  std::array<double, 6> energy_out_J{};
  std::uint8_t close_gripper = 0, gripper_closed = 0, object_grasped = 0, table_contact = 0;
  // Simulated trials (sim::run_trial's log rows; Ros2ChannelOptions::trial): the operator's
  // hand wrench on the handle [f N; tau Nm], the clutch, the operator phase and trial event
  // (sim::OperatorPhase, sim::TrialEvent) and the task error.
  std::array<double, 6> hand_wrench{};
  double task_error_rad = 0.0;
  std::int32_t trial_phase = 0, trial_event = 0;
  std::uint8_t clutch = 0;
  // The networked programs (`nudge slave`, `nudge master`; mcap/node_fill.hpp): the cue
  // wrench in master axes [f N; tau Nm] (Ros2ChannelOptions::cue_wrench), and the
  // /nudge/guidance fields this record does not have (bit k: kGuidanceFields[k], written as
  // NaN, e.g. the slave's fields on the master before its first state arrived).
  std::array<double, 6> cue_wrench{};
  std::uint64_t guidance_unavailable = 0;
};
static_assert(std::is_trivially_copyable_v<TickRecord>);

// One output channel: its MCAP schema and channel, and the encoder that turns a record
// into the message's bytes. encode() runs on the recorder thread (it may allocate); it
// appends to out (cleared before each call) and returns false to skip this record on this
// channel (e.g. a decimated channel). An exception from it fails the recording.
struct RecordChannel {
  std::string topic;             // "/nudge/joint_states"
  std::string message_encoding;  // "cdr", "json"
  std::string schema_name;       // "sensor_msgs/msg/JointState"; empty: no schema
  std::string schema_encoding;   // "ros2msg", "jsonschema"
  std::string schema_data;       // the schema text
  std::map<std::string, std::string> metadata;
  std::function<bool(const TickRecord&, std::vector<std::uint8_t>& out)> encode;
};

struct RecorderOptions {
  std::size_t ring_capacity = 8192;  // records (rounded up to a power of two): 8 s at 1 kHz
  std::int64_t time_offset_ns = 0;   // added to t_ns for the log/publish times (steady -> epoch)
  WriterOptions writer;
};

struct RecorderReport {
  std::uint64_t pushed = 0;         // records accepted by push()
  std::uint64_t dropped = 0;        // records push() refused (ring full)
  std::uint64_t written = 0;        // records the recorder thread encoded and wrote
  std::uint64_t tick_gaps = 0;      // places where TickRecord::tick jumped by more than 1
  std::uint64_t missing_ticks = 0;  // ticks missing between consecutive written records
  WriterStats writer;
};

class Recorder {
 public:
  // Opens the file, writes schemas and channels, preallocates the ring and starts the
  // recorder thread. Throws WriteError / std::invalid_argument (no channel, an encoder
  // missing, a bad option). Non-RT.
  Recorder(const std::filesystem::path& path, std::vector<RecordChannel> channels, RecorderOptions options = {});
  ~Recorder();  // close() if still open, errors swallowed
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  // RT side (one producer thread): copies the record into the ring. Never allocates,
  // locks, blocks or throws. false: the ring was full (the record is dropped and counted)
  // or the recorder is closed.
  bool push(const TickRecord& r) noexcept {
    if (!accepting_.load(std::memory_order_relaxed)) {
      late_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    if (!ring_.push(r)) return false;
    pushed_.fetch_add(1, std::memory_order_relaxed);
    return true;
  }
  // Non-RT producers that can wait (a simulation, not the real-time loop): back-pressure
  // instead of a drop. Waits (polling every 0.2 ms) while the ring is full, for as long as
  // the recorder keeps writing; max_stall without a record written while the ring stays
  // full is a stall (a wedged disk or encoder): the recording is then failed (close() throws
  // with the reason) instead of the producer hanging. Never counts a drop while the
  // recorder works. false: the recording failed, stalled or is closed.
  bool push_waiting(const TickRecord& r, std::chrono::nanoseconds max_stall = std::chrono::seconds(30));
  std::uint64_t dropped() const noexcept { return ring_.dropped() + late_.load(std::memory_order_relaxed); }
  // Any thread: true once writing has failed (disk full, an encoder threw); close() then
  // throws with the reason. Records keep being drained (and counted as not written).
  bool failed() const noexcept { return failed_.load(std::memory_order_acquire) || stalled_.load(std::memory_order_acquire); }
  std::uint64_t written() const noexcept { return written_.load(std::memory_order_relaxed); }

  // Non-RT, after the producer has stopped pushing (the loop stopped): stops accepting,
  // drains every record already pushed, writes the summary and
  // closes the file. Throws WriteError if the recording failed (the message says why and
  // how many records were lost); the report is then in last_report(). Call once.
  RecorderReport close();
  const RecorderReport& last_report() const noexcept { return report_; }

 private:
  void run() noexcept;
  void write_one(const TickRecord& r);

  std::vector<RecordChannel> channels_;
  std::vector<std::uint16_t> channel_ids_;
  RecorderOptions options_;
  Writer writer_;
  runtime::SpscRing<TickRecord> ring_;
  std::atomic<bool> accepting_{true}, stop_{false}, failed_{false}, stalled_{false};
  std::atomic<std::uint64_t> pushed_{0}, late_{0}, written_{0};
  std::vector<std::uint8_t> buffer_;
  bool have_last_ = false;
  std::uint64_t last_tick_ = 0, tick_gaps_ = 0, missing_ticks_ = 0, not_written_ = 0;
  std::string error_;
  std::string stall_error_;  // written by the producer before stalled_ is set
  bool closed_ = false;
  RecorderReport report_;
  std::thread thread_;
};

}  // namespace nudge::mcap
