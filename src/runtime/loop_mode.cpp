#include "nudge/runtime/loop_mode.hpp"

namespace nudge::runtime {

const char* to_string(LoopMode m) noexcept {
  switch (m) {
    case LoopMode::kWaitingForInput: return "waiting_for_input";
    case LoopMode::kWaitingForNeutral: return "waiting_for_neutral";
    case LoopMode::kResuming: return "resuming";
    case LoopMode::kRunning: return "running";
    case LoopMode::kWatchdogStop: return "watchdog_stop";
    case LoopMode::kPaused: return "paused";
    case LoopMode::kFault: return "fault";
    case LoopMode::kSlaveStall: return "slave_stall";
  }
  return "unknown";
}

namespace {
// Fresh input after a stop or a wait: the operator's input ramps in from zero (or at once
// without a ramp), so nothing accumulated while stopped is replayed as a jump.
ModeState begin_resume(hw::TimeNs now_ns, double resume_ramp_s) noexcept {
  ModeState s;
  s.ramp_start_ns = now_ns;
  s.mode = resume_ramp_s > 0.0 ? LoopMode::kResuming : LoopMode::kRunning;
  s.gain = s.mode == LoopMode::kRunning ? 1.0 : 0.0;
  return s;
}
}  // namespace

ModeTransition next_mode(const ModeState& state, const ModeInput& in, double resume_ramp_s) noexcept {
  ModeTransition t{state, false};
  ModeState& s = t.next;
  if (!is_latched(s.mode)) {
    if (!in.fresh) {
      if (s.mode == LoopMode::kRunning || s.mode == LoopMode::kResuming || s.mode == LoopMode::kWaitingForNeutral) {
        t.watchdog_trip = true;
        s.mode = LoopMode::kWatchdogStop;
      } else if (s.mode == LoopMode::kPaused) {
        s.mode = LoopMode::kWatchdogStop;
      }
    } else if (in.pause) {
      s.mode = LoopMode::kPaused;
    } else {
      switch (s.mode) {
        case LoopMode::kWaitingForInput:
        case LoopMode::kWatchdogStop:
        case LoopMode::kPaused: s.mode = LoopMode::kWaitingForNeutral; [[fallthrough]];
        case LoopMode::kWaitingForNeutral:
          if (!in.needs_neutral || in.handle_neutral) s = begin_resume(in.now_ns, resume_ramp_s);
          break;
        case LoopMode::kResuming:
          s.gain = static_cast<double>(in.now_ns - s.ramp_start_ns) / (resume_ramp_s * 1e9);
          if (s.gain >= 1.0) {
            s.gain = 1.0;
            s.mode = LoopMode::kRunning;
          }
          break;
        case LoopMode::kRunning:
        case LoopMode::kFault:
        case LoopMode::kSlaveStall: break;
      }
    }
  }
  if (!is_engaged(s.mode)) s.gain = 0.0;
  return t;
}

}  // namespace nudge::runtime
