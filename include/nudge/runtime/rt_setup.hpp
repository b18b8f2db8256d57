#pragma once
// Real-time options for a 1 kHz loop thread: SCHED_FIFO, CPU pinning, locked memory. Used by
// ControlLoop's thread and by `nudge master|slave` for their loop. Applied once, before the
// loop (not real-time code). A refused option (no CAP_SYS_NICE, a CPU that does not exist)
// is reported, never fatal: the loop still runs, as SCHED_OTHER.
#include <string>

namespace nudge::runtime {

struct RtOptions {
  bool sched_fifo = false;
  int fifo_priority = 80;    // 1..99
  int cpu_affinity = -1;     // CPU index, -1: any
  bool lock_memory = false;  // mlockall(MCL_CURRENT | MCL_FUTURE), the whole process
};

struct RtSetupReport {
  bool sched_fifo = false, affinity = false, memory_locked = false;
  std::string messages;  // why an option could not be applied
};

// Applies `o` to the calling thread (mlockall: to the process).
RtSetupReport apply_rt_options(const RtOptions& o);

}  // namespace nudge::runtime
