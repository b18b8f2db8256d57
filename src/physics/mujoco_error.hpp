#pragma once
// MuJoCo reports fatal errors (mju_error: an exhausted mjData arena, a GL context without the
// functions it needs, ...) through the global hook mju_user_error. With no hook it prints,
// waits for Enter and exits the process; a hook that returns lets MuJoCo carry on in a broken
// state. nudge installs one hook (once, for the process) that jumps back to the innermost
// guarded() call on the same thread, so the caller can stop safely: the slave's step returns
// kFault, setup code throws. Outside guarded() the hook prints the message and aborts.
//
// longjmp skips destructors: the callable passed to guarded() must hold only trivially
// destructible objects while it is inside MuJoCo (Eigen fixed-size types and raw pointers are
// fine; no std::string, std::vector or unique_ptr created inside it).
#include <csetjmp>
#include <string>

namespace nudge::physics::detail {

struct MujocoErrorTrap {
  std::jmp_buf env;
  char message[512] = {};
  MujocoErrorTrap* outer = nullptr;
};

// The innermost trap of this thread (null: none) and the one-time hook installation.
MujocoErrorTrap*& current_mujoco_trap() noexcept;
void install_mujoco_error_hook() noexcept;

// Runs f(); returns true, or false with trap.message set if MuJoCo raised a fatal error in it.
// Real-time safe: no allocation (one setjmp, a few tens of ns).
template <class F>
bool guarded(MujocoErrorTrap& trap, F&& f) noexcept {
  install_mujoco_error_hook();
  trap.outer = current_mujoco_trap();
  current_mujoco_trap() = &trap;
  if (setjmp(trap.env) != 0) {  // NOLINT: longjmp target for the hook
    current_mujoco_trap() = trap.outer;
    return false;
  }
  f();
  current_mujoco_trap() = trap.outer;
  return true;
}

// For setup code: runs f() and throws std::runtime_error("<what>: MuJoCo: <message>") on a
// MuJoCo fatal error.
template <class F>
void guarded_or_throw(const char* what, F&& f);

}  // namespace nudge::physics::detail

#include <stdexcept>

template <class F>
void nudge::physics::detail::guarded_or_throw(const char* what, F&& f) {
  MujocoErrorTrap trap;
  if (!guarded(trap, static_cast<F&&>(f))) throw std::runtime_error(std::string(what) + ": MuJoCo: " + trap.message);
}
