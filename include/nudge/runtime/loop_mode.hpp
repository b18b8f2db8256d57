#pragma once
// The loop's operating modes and the state machine between them, as a pure function of one
// tick's inputs (no clock, device or slave: tested alone). ControlLoop::step applies it;
// acknowledgements (latched -> kWaitingForInput) and slave faults and stalls (-> latched)
// are decided around it, in the tick. See loop.hpp for what each mode does to the arm.
#include <cstdint>

#include "nudge/hw/master_device.hpp"

namespace nudge::runtime {

enum class LoopMode : std::uint8_t {
  kWaitingForInput,    // no valid, fresh master sample yet
  kWaitingForNeutral,  // PV: fresh input, handle not yet back near zero
  kResuming,           // operator input ramping in
  kRunning,
  kWatchdogStop,  // stale or missing input: slave commanded to rest
  kPaused,        // paused from the UI: slave commanded to rest (same path)
  kFault,         // slave reported a fault: stop ramp, latched until acknowledged
  kSlaveStall,    // slave monitor tripped: stop ramp, latched until acknowledged
};
const char* to_string(LoopMode m) noexcept;
inline bool is_latched(LoopMode m) noexcept { return m == LoopMode::kFault || m == LoopMode::kSlaveStall; }

// The mode part of the loop's state.
struct ModeState {
  LoopMode mode = LoopMode::kWaitingForInput;
  hw::TimeNs ramp_start_ns = 0;  // when the current input ramp began
  double gain = 0.0;             // 0..1 applied to the operator's input (0 unless engaged)
};

// One tick's inputs to the state machine.
struct ModeInput {
  hw::TimeNs now_ns = 0;
  bool fresh = false;           // a valid master sample within the watchdog timeout
  bool pause = false;           // the UI asks for a pause
  bool needs_neutral = false;   // PV coupling: resuming waits for a neutral handle
  bool handle_neutral = false;  // the handle is within the resume thresholds on the driven axes
};

struct ModeTransition {
  ModeState next;
  bool watchdog_trip = false;  // an engaged (or waiting) loop lost its input this tick
};

// Unlatched modes: stale input -> kWatchdogStop; a pause -> kPaused; fresh input from a stop
// or wait -> kWaitingForNeutral, then (VV, or PV with a neutral handle) the input ramps in
// over resume_ramp_s (kResuming) to kRunning. Latched modes (kFault, kSlaveStall) are
// returned unchanged. The gain is 0 outside kResuming/kRunning.
ModeTransition next_mode(const ModeState& state, const ModeInput& in, double resume_ramp_s) noexcept;

inline bool is_engaged(LoopMode m) noexcept { return m == LoopMode::kRunning || m == LoopMode::kResuming; }

}  // namespace nudge::runtime
