#include "nudge/runtime/rt_setup.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>

namespace nudge::runtime {

RtSetupReport apply_rt_options(const RtOptions& o) {
  RtSetupReport r;
  if (o.lock_memory) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0)
      r.memory_locked = true;
    else
      r.messages += std::string("mlockall: ") + std::strerror(errno) + "; ";
  }
  if (o.cpu_affinity >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    if (o.cpu_affinity < CPU_SETSIZE) CPU_SET(o.cpu_affinity, &set);
    const int e = o.cpu_affinity < CPU_SETSIZE ? pthread_setaffinity_np(pthread_self(), sizeof set, &set) : EINVAL;
    if (e == 0)
      r.affinity = true;
    else
      r.messages += "affinity (CPU " + std::to_string(o.cpu_affinity) + "): " + std::strerror(e) + "; ";
  }
  if (o.sched_fifo) {
    sched_param sp{};
    sp.sched_priority = o.fifo_priority;
    const int e = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
    if (e == 0)
      r.sched_fifo = true;
    else
      r.messages += "SCHED_FIFO (priority " + std::to_string(o.fifo_priority) + "): " + std::strerror(e) + "; ";
  }
  return r;
}

}  // namespace nudge::runtime
