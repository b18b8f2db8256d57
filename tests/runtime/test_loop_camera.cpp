// The loop's controller sees the object through its ObjectPoseSource (here the simulated
// camera of the offline trials), not the slave's true pose.
#include <gtest/gtest.h>

#include <cmath>

#include "nudge/runtime/loop.hpp"
#include "nudge/sim/camera.hpp"
#include "support/fakes.hpp"

using namespace nudge;
using namespace nudge::runtime;
using nudge::sim::SimulatedCamera;

TEST(SimulatedCamera, TheLoopControllerSeesTheSensedPoseNotTheTrueOne) {
  auto m = model::viper850();
  auto run = [&](ObjectPoseSource* src) {
    auto ctl = control::make_controller(m, control::default_control_settings(), control::parse_condition("S+PV"));
    test::IntegratorSlave slave;
    slave.reset(test::kHome, test::object_in_front(m, test::kHome));
    test::ScriptedDevice dev;
    dev.sample.valid = true;
    ControlLoop loop(ctl, slave, dev);
    loop.set_object_source(src);
    TimeNs t = 1'000'000'000;
    for (int k = 0; k < 5; ++k) {
      dev.sample.t_ns = (t += 1'000'000);
      loop.step(t);
    }
    return loop.output().task.distance_m;
  };
  sim::ObjectSensorSpec spec;
  spec.bias_position_m = 0.05;  // 5 cm per component: the distance visibly changes
  SimulatedCamera cam(spec, 1, 2);
  const double d_true = run(nullptr), d_cam = run(&cam);
  EXPECT_GT(std::abs(d_cam - d_true), 0.01);
  EXPECT_GT(cam.samples(), 0u);
}
