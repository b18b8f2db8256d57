#pragma once
// Shared helpers of the fuzz targets. Each target defines
//   int nudge_fuzz_<name>(const std::uint8_t* data, std::size_t size)
// and, when built for libFuzzer (NUDGE_LIBFUZZER), the LLVMFuzzerTestOneInput entry point
// that calls it. tests/faults/test_fuzz_replay.cpp compiles the same functions without
// libFuzzer and replays fuzz/corpus/<name>/ and fuzz/regressions/<name>/ through them.
//
// An invariant that does not hold aborts (libFuzzer records the input as a crash).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "nudge/control/condition.hpp"
#include "nudge/math/types.hpp"

inline constexpr int kViperDof = 6;  // the 6-joint Viper S850 these tests drive

#define NUDGE_FUZZ_CHECK(cond, what)                                                       \
  do {                                                                                     \
    if (!(cond)) ::nudge::fuzz::fail(#cond, what, __FILE__, __LINE__);                     \
  } while (0)

#ifdef NUDGE_LIBFUZZER
#define NUDGE_FUZZ_ENTRY(name)                                                             \
  extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {     \
    return nudge_fuzz_##name(data, size);                                                  \
  }
#else
#define NUDGE_FUZZ_ENTRY(name)
#endif

namespace nudge::fuzz {

[[noreturn]] inline void fail(const char* cond, const char* what, const char* file, int line) {
  std::fprintf(stderr, "%s:%d: fuzz invariant violated: %s (%s)\n", file, line, what, cond);
  std::fflush(stderr);
  std::abort();
}

inline std::string as_string(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

template <class Derived>
bool all_finite(const Eigen::MatrixBase<Derived>& m) {
  return m.allFinite();
}

// Steps a controller made from settings `s` for every paper condition for `ticks` ticks from
// q0 with a fixed master deflection and checks the output: finite, within the velocity
// limits, a finite and saturated master wrench. Construction may reject the settings
// (std::invalid_argument): that is a clear error, not a bug.
inline void check_controllers(const model::Model& robot, const control::ControlSettings& s, const JointVec& q0,
                              const Pose& base_T_object, int ticks) {
  for (const control::Condition& c : control::kPaperConditions) {
    std::unique_ptr<control::Controller> ctrl;
    try {
      ctrl = std::make_unique<control::Controller>(control::make_controller(robot, s, c));
    } catch (const std::invalid_argument&) {
      continue;
    }
    const auto& cp = s.coupling(c);
    control::ControlInput in;
    in.q = q0;
    in.base_T_object = base_T_object;
    in.master.x << 0.03, -0.02, 0.02, 0.1, 0.0, -0.1;
    in.master.xd << 0.05, 0.05, -0.05, 0.2, 0.1, 0.1;
    control::ControlOutput out;
    JointVec q = q0;
    for (int k = 0; k < ticks; ++k) {
      in.q = q;
      ctrl->step(in, out);
      NUDGE_FUZZ_CHECK(out.qd_command.allFinite(), "controller command not finite");
      NUDGE_FUZZ_CHECK(out.master_wrench.allFinite(), "master wrench not finite");
      NUDGE_FUZZ_CHECK(std::isfinite(out.cost), "cost not finite");
      for (int j = 0; j < kViperDof; ++j)
        NUDGE_FUZZ_CHECK(std::abs(out.qd_command[j]) <= robot.qd_max[j] * (1.0 + 1e-9),
                         "joint velocity above the model's limit");
      NUDGE_FUZZ_CHECK(out.master_wrench.head<3>().norm() <= cp.max_force_N * (1.0 + 1e-9) + 1e-9 &&
                           out.master_wrench.tail<3>().norm() <= cp.max_torque_Nm * (1.0 + 1e-9) + 1e-9,
                       "master wrench above the device limit");
      q += out.qd_command * s.common.dt_s;
    }
  }
}

}  // namespace nudge::fuzz
