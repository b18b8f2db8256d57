#pragma once
// --record FILE.mcap and --record-compression for the commands that run the 1 kHz loop
// (loop; slave and master: their tick fills and pushes the record itself, push_tick) and for the simulated trial (trial: push_waiting after the trial, from its log
// rows; docs/recording.md). The loop's log ring is drained on the command's own (non-RT)
// thread; each record becomes a mcap::TickRecord (mcap::fill_from_log) pushed into the
// mcap::Recorder, whose thread encodes the ROS 2 channels (mcap::ros2_channels) and writes.
// The tick itself only pushes the log record, as without --record.
#include <CLI/CLI.hpp>

#include <chrono>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <map>
#include <string>
#include <vector>

#include "nudge/mcap/recorder.hpp"
#include "nudge/mcap/ros2_channels.hpp"
#include "nudge/mcap/tick_fill.hpp"
#include "nudge/model/model.hpp"
#include "nudge/runtime/loop.hpp"
#include "nudge/study/mcap_export.hpp"

namespace nudge::app {

struct RecordArgs {
  std::string path;  // "": no recording
  std::string compression = "zstd";
};

inline void add_record_options(CLI::App& sub, RecordArgs& a) {
  sub.add_option("--record", a.path,
                 "Record every tick to this MCAP file (ROS 2 messages: /joint_states, /nudge/...; docs/recording.md)");
  sub.add_option("--record-compression", a.compression, "--record: chunk compression: zstd, lz4 or none")
      ->check(CLI::IsMember({"zstd", "lz4", "none"}))
      ->capture_default_str();
}

// Epoch minus steady clock now: added to the loop's steady-clock tick times for epoch log
// times and stamps (what ROS 2 tools expect).
inline std::int64_t epoch_offset_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
             .count() -
         runtime::steady_now_ns();
}

// One recording of a loop run (or of a simulated trial). Construct before the loop starts
// (a bad path throws here, naming the option and the file); push() from the thread that
// drains the log; finish() after the loop stopped.
class LoopRecording {
 public:
  // The loop's recording: the eight ROS 2 channels, epoch times.
  LoopRecording(const RecordArgs& a, const model::Model& robot) : LoopRecording(a, robot, {}, epoch_offset_ns()) {}
  // Any channel options (a trial's: study::trial_log_channel_options) and time offset (0: the
  // record's own times, e.g. simulated time from the trial's start).
  LoopRecording(const RecordArgs& a, const model::Model& robot, mcap::Ros2ChannelOptions ro,
                std::int64_t time_offset_ns, const std::map<std::string, std::string>& trial_metadata = {})
      : path_(a.path), compression_(a.compression), nq_(robot.nq) {
    mcap::RecorderOptions opt;
    opt.time_offset_ns = time_offset_ns;
    opt.writer.compression = mcap::parse_compression(a.compression);
    ro.stamp_offset_ns = opt.time_offset_ns;
    try {
      recorder_ = std::make_unique<mcap::Recorder>(
          a.path, mcap::ros2_channels(study::joint_names(robot), ro, trial_metadata), opt);
    } catch (const mcap::WriteError& e) {
      throw std::runtime_error("--record " + a.path + ": cannot write the recording: " + e.what());
    }
  }

  // The log ring's drain callback: one record -> one TickRecord into the recorder's ring.
  void push(const runtime::LogRecord& r) noexcept {
    mcap::fill_from_log(r, nq_, tick_);
    ++offered_;
    recorder_->push(tick_);
  }

  // The same with the tick number given (`nudge console`: its loop restarts at every trial,
  // ConsoleSession::set_log_tap numbers the ticks on across the restarts).
  void push(const runtime::LogRecord& r, std::uint64_t tick) noexcept {
    mcap::fill_from_log(r, nq_, tick_);
    tick_.tick = tick;
    ++offered_;
    recorder_->push(tick_);
  }

  // A record the tick filled itself (`nudge slave`, `nudge master`: mcap/node_fill.hpp), from
  // the real-time thread: Recorder::push (no allocation, lock or wait; a full ring counts a
  // drop).
  void push_tick(const mcap::TickRecord& r) noexcept {
    ++offered_;
    recorder_->push(r);
  }

  // Back-pressure instead of a drop, for producers that may wait (a simulation, not the
  // real-time loop): waits while the recorder's ring is full. false: the recording failed
  // (the record is counted as not written; finish() says why).
  bool push_waiting(const mcap::TickRecord& r) {
    ++offered_;
    return recorder_->push_waiting(r);
  }

  // Stops the recorder, writes the summary. Keeps a write error (returned by error()) so
  // that the caller can still print its own summary first.
  const mcap::RecorderReport& finish() {
    try {
      report_ = recorder_->close();
    } catch (const std::exception& e) {
      report_ = recorder_->last_report();
      error_ = std::string("--record ") + path_ + ": " + e.what();
    }
    return report_;
  }
  const std::string& error() const noexcept { return error_; }

  // "recording: FILE (zstd): N records written, D dropped, M missing ticks, B bytes"
  void print(std::ostream& os) const {
    os << "recording: " << path_ << " (" << compression_ << "): " << report_.written << " records written, "
       << report_.dropped << " dropped, " << report_.missing_ticks << " missing ticks, " << report_.writer.message_count
       << " messages, " << report_.writer.bytes_written << " bytes" << (error_.empty() ? "" : "; FAILED: " + error_)
       << "\n";
  }
  nlohmann::json to_json() const {
    return {{"path", path_},
            {"compression", compression_},
            {"records", offered_},
            {"pushed", report_.pushed},
            {"written", report_.written},
            {"dropped", report_.dropped},
            {"tick_gaps", report_.tick_gaps},
            {"missing_ticks", report_.missing_ticks},
            {"messages", report_.writer.message_count},
            {"chunks", report_.writer.chunk_count},
            {"bytes", report_.writer.bytes_written},
            {"error", error_}};
  }

 private:
  std::string path_, compression_;
  int nq_ = 0;
  std::unique_ptr<mcap::Recorder> recorder_;
  mcap::TickRecord tick_;
  std::uint64_t offered_ = 0;
  mcap::RecorderReport report_;
  std::string error_;
};

}  // namespace nudge::app
