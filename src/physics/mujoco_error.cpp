#include "mujoco_error.hpp"

#include <mujoco/mujoco.h>

#include <cstdio>
#include <cstdlib>

namespace nudge::physics::detail {
namespace {

extern "C" void on_mujoco_error(const char* msg) {
  MujocoErrorTrap* trap = current_mujoco_trap();
  if (!trap) {
    std::fprintf(stderr, "nudge: MuJoCo fatal error outside a guarded call: %s\n", msg ? msg : "(no message)");
    std::abort();
  }
  std::snprintf(trap->message, sizeof trap->message, "%s", msg ? msg : "(no message)");
  std::longjmp(trap->env, 1);
}

}  // namespace

MujocoErrorTrap*& current_mujoco_trap() noexcept {
  thread_local MujocoErrorTrap* trap = nullptr;
  return trap;
}

void install_mujoco_error_hook() noexcept {
  static const bool installed = (mju_user_error = on_mujoco_error, true);  // once, thread-safe
  (void)installed;
}

}  // namespace nudge::physics::detail
