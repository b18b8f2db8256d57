// The trial runner's per-tick observer, and `nudge render --trial` end to end: PNG frames of
// a whole MuJoCo trial at a rate of simulated time (skipped without an offscreen GL context).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "nudge/control/condition.hpp"
#include "nudge/physics/render.hpp"
#include "nudge/physics/table_cost.hpp"
#include "nudge/sim/kinematic_slave.hpp"
#include "nudge/sim/trial.hpp"
#include "nudge/slaves/physics_scene.hpp"
#include "physics_test_util.hpp"

namespace nudge::physics {
namespace {

namespace fs = std::filesystem;

struct Recorder final : sim::TrialObserver {
  std::vector<double> t;
  std::vector<JointVec> q;
  void on_tick(double t_s, const hw::Slave& slave) override {
    t.push_back(t_s);
    q.push_back(slave.state().q);
  }
};

void expect_observed_every_tick(hw::Slave& slave, const control::CostTerm* extra_cost) {
  sim::TrialConfig cfg = sim::default_trial_config();
  cfg.trial.log_enabled = false;
  const auto cond = control::parse_condition("S+PV");
  const sim::Subject subject = sim::draw_subject(cfg.population, 3);
  const sim::TrialResult plain = sim::run_trial(cfg, cond, subject, slave, nullptr, 1, extra_cost);
  Recorder rec;
  const sim::TrialResult observed = sim::run_trial(cfg, cond, subject, slave, nullptr, 1, extra_cost, &rec);
  // Watching does not change the trial.
  EXPECT_EQ(sim::result_json(plain), sim::result_json(observed));
  EXPECT_TRUE(observed.success);
  const double dt = cfg.control.common.dt_s;
  // t = 0 (after the reset, at the home pose), then k·dt after every slave step up to the end.
  ASSERT_EQ(rec.t.size(), static_cast<std::size_t>(std::lround(observed.sim_time_s / dt)) + 1);
  for (std::size_t k = 0; k < rec.t.size(); ++k) ASSERT_DOUBLE_EQ(rec.t[k], static_cast<double>(k) * dt);
  EXPECT_DOUBLE_EQ(rec.t.back(), observed.sim_time_s);
  EXPECT_TRUE(rec.q.front().isApprox(cfg.scene.q_home, 1e-12));
  EXPECT_EQ(rec.q.back(), slave.state().q);  // the last call saw the final state
}

TEST(TrialObserver, SeesEveryTickAndChangesNothingKinematic) {
  sim::KinematicSlave slave(sim::default_trial_config().scene);
  expect_observed_every_tick(slave, nullptr);
}

TEST(TrialObserver, SeesEveryTickAndChangesNothingMujoco) {
  const sim::Scene s = sim::default_trial_config().scene;
  const PhysicsOptions popt = slaves::physics_options(s);
  MujocoSlave slave(sim::scene_robot(s), popt);
  TableCostTerm cue(TableCost(sim::scene_robot(s), popt.scene, popt.gripper));
  expect_observed_every_tick(slave, &cue);
}

#ifdef NUDGE_BINARY
std::string run_capture(const std::string& cmd, int& status) {
  std::string out;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return out;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  status = ::pclose(p);
  return out;
}

TEST(RenderCli, TrialFramesAtTheRequestedRateOfSimulatedTime) {
  if (!offscreen_rendering_available()) GTEST_SKIP() << "no EGL surfaceless context here";
  const fs::path dir = fs::temp_directory_path() / ("nudge_render_trial_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const double fps = 2.0;
  const int w = 64, h = 48;
  int status = -1;
  const std::string out =
      run_capture(std::string(NUDGE_BINARY) + " render --trial --condition S+PV --subject-seed 3 --trial-seed 1 --fps 2"
                      " --width 64 --height 48 --out " + dir.string() + " 2>" + (dir.string() + ".err"),
                  status);
  ASSERT_EQ(status, 0) << out;
  const nlohmann::json r = nlohmann::json::parse(out);
  EXPECT_TRUE(r.at("success").get<bool>());
  // One frame at t = k / fps for every k with k / fps <= the trial's end.
  const double t_end = r.at("sim_time_s").get<double>();
  const int expected = static_cast<int>(std::floor(t_end * fps + 1e-9)) + 1;
  ASSERT_GE(expected, 4);
  std::vector<std::vector<std::uint8_t>> frames;
  for (int k = 0;; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%05d.png", k);
    if (!fs::exists(dir / name)) break;
    const Image img = read_png((dir / name).string());  // decodes
    EXPECT_EQ(img.width, w);
    EXPECT_EQ(img.height, h);
    frames.push_back(img.rgb);
  }
  ASSERT_EQ(static_cast<int>(frames.size()), expected);
  // The arm moves (and the block is lifted): the pictures change. Before the operator's first
  // motion a few frames may repeat.
  std::set<std::size_t> distinct;  // by hash of the pixels
  for (const auto& f : frames)
    distinct.insert(std::hash<std::string_view>{}(std::string_view(reinterpret_cast<const char*>(f.data()), f.size())));
  EXPECT_GE(distinct.size(), frames.size() / 2 + 1);
  EXPECT_NE(frames.front(), frames.back());
  // Same trial as `nudge trial --slave mujoco` (the same slave, cue and seeds).
  const std::string trial_out = run_capture(std::string(NUDGE_BINARY) +
                                                " trial --slave mujoco --condition S+PV --subject-seed 3 --trial-seed 1",
                                            status);
  const nlohmann::json t = nlohmann::json::parse(trial_out);
  EXPECT_EQ(t.at("sim_time_s"), r.at("sim_time_s"));
  EXPECT_EQ(t.at("success"), r.at("success"));
  fs::remove_all(dir);
  fs::remove(dir.string() + ".err");
}

TEST(RenderCli, StudyStemRerunsThatTrial) {
  if (!offscreen_rendering_available()) GTEST_SKIP() << "no EGL surfaceless context here";
  // A minimal study folder: the protocol's subject seed and the trial record's condition
  // and seed are what the rerun must use.
  const fs::path dir = fs::temp_directory_path() / ("nudge_render_study_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "trials");
  const std::uint64_t subject_seed = 4294279809680864835ULL, trial_seed = 17199460482478555716ULL;
  {
    nlohmann::json p;
    p["slave"] = "mujoco";
    p["subjects"] = nlohmann::json::array({{{"id", "S02"}, {"subject_seed", 7}}, {{"id", "S01"}, {"subject_seed", subject_seed}}});
    std::ofstream(dir / "protocol.json") << p.dump();
    nlohmann::json t{{"condition", "T+VV"}, {"trial_seed", trial_seed}, {"slave", "mujoco"}, {"success", false}};
    std::ofstream(dir / "trials" / "S01_t07_T+VV_r1.json") << t.dump();
  }
  int status = -1;
  const std::string out = run_capture(std::string(NUDGE_BINARY) + " render --trial --study " + dir.string() +
                                          " --stem S01_t07_T+VV_r1 --until 1 --fps 2 --width 32 --height 24 --out " +
                                          (dir / "frames").string() + " 2>/dev/null",
                                      status);
  ASSERT_EQ(status, 0) << out;
  const nlohmann::json r = nlohmann::json::parse(out);
  EXPECT_EQ(r.at("condition"), "T+VV");
  EXPECT_EQ(r.at("subject_seed").get<std::uint64_t>(), subject_seed);
  EXPECT_EQ(r.at("trial_seed").get<std::uint64_t>(), trial_seed);
  EXPECT_DOUBLE_EQ(r.at("sim_time_s").get<double>(), 1.0);  // --until cut it
  EXPECT_TRUE(fs::exists(dir / "frames" / "frame_00002.png"));
  EXPECT_FALSE(fs::exists(dir / "frames" / "frame_00003.png"));
  fs::remove_all(dir);
}

TEST(RenderCli, BadTrialInputIsAClearError) {
  int status = -1;
  run_capture(std::string(NUDGE_BINARY) + " render --trial --condition X+YZ --out /tmp/nudge_render_bad 2>/dev/null",
              status);
  EXPECT_NE(status, 0);
  run_capture(std::string(NUDGE_BINARY) + " render --trial --subject-seed -1 --out /tmp/nudge_render_bad 2>/dev/null",
              status);
  EXPECT_NE(status, 0);  // not wrapped to 2^64 - 1
  run_capture(std::string(NUDGE_BINARY) + " render --trial --study /nonexistent --stem S01_t01_S+PV_r1 --out "
                                          "/tmp/nudge_render_bad 2>/dev/null",
              status);
  EXPECT_NE(status, 0);
}
#endif

}  // namespace
}  // namespace nudge::physics
