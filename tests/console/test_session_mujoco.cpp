// `nudge console --slave mujoco`: the console session on the MuJoCo slave with the table
// cost as the extra cue term (wired as apps/nudge/cmd_console.cpp does), driven by the
// closed-loop scripted operator through the browser input path. The session's 1 kHz loop
// runs on its own thread in real time; this thread plays the server (state at 100 Hz, input
// at 100 Hz).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <thread>

#include "nudge/console/session.hpp"
#include "nudge/physics/mujoco_slave.hpp"
#include "nudge/physics/options.hpp"
#include "nudge/physics/table_cost.hpp"
#include "nudge/sim/scene.hpp"
#include "nudge/slaves/physics_scene.hpp"
#include "scripted_operator.hpp"

inline constexpr int kViperDof = 6;  // the 6-joint Viper S850 these tests drive

using namespace nudge;
using nlohmann::json;

namespace {

struct MujocoConsole {
  console::SessionOptions so;
  physics::PhysicsOptions popt;
  std::unique_ptr<console::ConsoleSession> session;
  explicit MujocoConsole(const std::string& condition) {
    so.input = console::InputKind::kBrowser;
    so.condition = condition;
    popt = slaves::physics_options(so.scene);
    auto slave = physics::make_mujoco_slave(sim::scene_robot(so.scene), popt);
    auto cue = std::make_unique<physics::TableCostTerm>(
        physics::TableCost(sim::scene_robot(so.scene), popt.scene, popt.gripper));
    session = std::make_unique<console::ConsoleSession>(so, std::move(slave), std::move(cue));
  }
  physics::TableCost table_cost() const {
    return physics::TableCost(sim::scene_robot(so.scene), popt.scene, popt.gripper);
  }
};

JointVec q_of(const json& s) {
  JointVec q = JointVec::Zero();
  for (int i = 0; i < kViperDof; ++i) q[i] = s["q"][i].get<double>();
  return q;
}

}  // namespace

TEST(ConsoleMujoco, SceneNamesTheSlaveAndTheExtraCost) {
  MujocoConsole c("S+PV");
  EXPECT_EQ(c.session->slave_name(), "mujoco");
  const json scene = json::parse(c.session->scene_json());
  EXPECT_EQ(scene["slave"], "mujoco");
  EXPECT_EQ(scene["extra_cost"], true);
  EXPECT_EQ(scene["extra_cost_in_loop"].get<bool>(), c.session->extra_cost_in_loop());
}

// Shared control, position-velocity coupling: the operator reaches, grasps and lifts the
// block in the physics simulation; state streams all along; the state's extra cost is the
// table cost at the state's q (independent evaluation), and it switches on near the table.
TEST(ConsoleMujoco, ScriptedOperatorGraspsAndLiftsTheBlock) {
  MujocoConsole c("S+PV");
  const json scene = json::parse(c.session->scene_json());
  console::testing::ScriptedOperator op;
  const physics::TableCost table = c.table_cost();
  const double rest_z = scene["object_rest"][2].get<double>();
  const double lift_h = scene["lift_height_m"].get<double>();

  const auto t0 = std::chrono::steady_clock::now();
  auto next = t0;
  std::uint64_t last_seq = 0;
  double last_t = -1.0, max_extra = 0.0, h_at_max_extra = 0.0, max_tool_travel = 0.0, max_lift = -1.0;
  int states = 0;
  bool grasped_seen = false, lifted = false;
  Vec3 tool0 = Vec3::Zero();
  double wall = 0.0;
  while (wall < 45.0 && !lifted) {
    next += std::chrono::milliseconds(10);
    std::this_thread::sleep_until(next);
    wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const json s = json::parse(c.session->make_state());
    ASSERT_EQ(s["type"], "state");
    ASSERT_GT(s["seq"].get<std::uint64_t>(), last_seq);
    last_seq = s["seq"].get<std::uint64_t>();
    ASSERT_GE(s["t"].get<double>(), last_t);
    last_t = s["t"].get<double>();
    ++states;
    const Vec3 tool(s["tool"][0], s["tool"][1], s["tool"][2]);
    if (states == 1) tool0 = tool;
    max_tool_travel = std::max(max_tool_travel, (tool - tool0).norm());

    const double extra = s["extra_cost"].get<double>();
    ASSERT_TRUE(std::isfinite(extra));
    EXPECT_NEAR(extra, table.value(q_of(s)), 1e-9 + 1e-9 * std::abs(extra));
    if (extra > max_extra) {
      max_extra = extra;
      h_at_max_extra = s["H"].get<double>();
    }

    const bool grasped = s["grip"]["grasped"].get<bool>();
    grasped_seen |= grasped;
    const double obj_z = s["object"][2].get<double>();
    if (grasped) max_lift = std::max(max_lift, obj_z - rest_z);
    if (grasped && obj_z - rest_z >= lift_h) lifted = true;
    if (std::getenv("NUDGE_TEST_DEBUG") && states % 100 == 0)
      std::printf("t %.1f mode %s stage %d lambda %s d %.3f\n", wall, s["mode"].get<std::string>().c_str(),
                  static_cast<int>(op.stage()), s["lambda"].dump().c_str(), s["d"].get<double>());
    // A fresh link starts from the neutral handle (PV resumes only from near zero).
    c.session->handle(wall < 0.3 ? console::InputMsg{} : op.step(s, wall));
  }
  const auto timing = c.session->timing();
  RecordProperty("wall_s", std::to_string(wall));
  std::printf("mujoco console: %s after %.1f s wall, %d states, %d missed grasps, tool travel %.3f m, "
              "max lift %.3f m, max table cost %.4g (loop H there %.4g), loop ticks %llu overruns %llu\n",
              lifted ? "lifted" : "NOT lifted", wall, states, op.misses(), max_tool_travel, max_lift, max_extra, h_at_max_extra,
              static_cast<unsigned long long>(timing.counters.ticks),
              static_cast<unsigned long long>(timing.counters.overruns));
  EXPECT_GT(max_tool_travel, 0.05) << "input did not move the robot";
  EXPECT_TRUE(grasped_seen) << "never grasped";
  EXPECT_TRUE(lifted) << "block not lifted " << lift_h << " m within 45 s (max " << max_lift << " m)";
  EXPECT_GT(states, 50);
  EXPECT_GT(timing.counters.ticks, 500u);
}

// The table term is zero at home and switches on as teleoperation drives the gripper down
// towards the table; with the runtime's support the loop's H(q) (and so the cues) carries it.
TEST(ConsoleMujoco, TableCostSwitchesOnNearTheTable) {
  MujocoConsole c("T+PV");
  const physics::TableCost table = c.table_cost();
  EXPECT_EQ(table.value(c.so.scene.q_home), 0.0);
  const auto t0 = std::chrono::steady_clock::now();
  auto next = t0;
  double wall = 0.0, extra = 0.0, h = 0.0, t_rest = -1.0;
  // Down until well inside h_min, then hands off: at rest q is the same for the tick's H and
  // the view's evaluation, so H = H_joint_limits + H_table >= H_table exactly.
  while (wall < 15.0 && (t_rest < 0.0 || wall - t_rest < 0.5)) {
    next += std::chrono::milliseconds(10);
    std::this_thread::sleep_until(next);
    wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const json s = json::parse(c.session->make_state());
    extra = s["extra_cost"].get<double>();
    h = s["H"].get<double>();
    EXPECT_NEAR(extra, table.value(q_of(s)), 1e-9 + 1e-9 * std::abs(extra));
    if (t_rest < 0.0 && extra > 0.2) t_rest = wall;
    // Gripper straight down in F_B: λ_i along each shown direction's downward component
    // (after a neutral start, as PV needs).
    console::InputMsg in;
    for (std::size_t i = 0; wall > 0.3 && t_rest < 0.0 && i < s["dirs"].size(); ++i) {
      const int axis = s["axis_map"][i][0].get<int>();
      const double down = -s["dirs"][i][2].get<double>() * s["axis_map"][i][1].get<double>();
      if (axis >= 0 && axis < 3) in.axes[static_cast<std::size_t>(axis)] = std::clamp(3.0 * down, -1.0, 1.0);
    }
    c.session->handle(in);
  }
  std::printf("table cost %.4g after %.1f s down, loop H %.4g\n", extra, wall, h);
  ASSERT_GT(t_rest, 0.0) << "gripper never came well within h_min of the table";
  ASSERT_GT(extra, 0.0);
  if (c.session->extra_cost_in_loop()) {
    EXPECT_GE(h, extra * (1.0 - 1e-6)) << "the loop's H lacks the table cost";
  }
}
