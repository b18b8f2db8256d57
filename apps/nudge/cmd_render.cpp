// `nudge render`: a PNG snapshot of the MuJoCo scene (arm, gripper, table, block), and the
// generated MJCF for inspection. Offscreen: EGL surfaceless, else OSMesa; no display needed.
//
//   nudge render --out frame.png                          # home pose of the default scene
//   nudge render --q "-0.2 -1.58 3.5 0 1.02 0" --out frame.png --width 1024 --height 768
//   nudge render --q-deg "0 -90 180 0 60 0" --close --settle 0.5 --out closed.png
//   nudge render --camera "0.45 0 0.2 1.6 150 -25" --out close_up.png
//   nudge render --dump-mjcf scene.xml                    # write the MJCF, no picture
//
// --object "x y yaw_deg" places the block (centre on the table); --settle runs that many
// seconds of physics under a zero joint-velocity command first (so the block rests and a
// closing gripper closes). Exit codes: 0 ok, 1 error (bad input, no GL context, I/O).
#include "command.hpp"

#if defined(NUDGE_HAVE_PHYSICS)
#include <cmath>
#include <fstream>
#include <iostream>
#include <memory>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "nudge/math/lie.hpp"
#include "nudge/model/robots.hpp"
#include "nudge/physics/mujoco_slave.hpp"
#include "nudge/physics/options.hpp"
#include "nudge/physics/render.hpp"
#include "nudge/sim/scene.hpp"

namespace {

struct Options {
  std::string out, dump_mjcf, q, q_deg, object, camera;
  int width = 800, height = 600;
  double settle_s = 0.0;
  bool close = false;
};

// Exactly n finite numbers separated by spaces or commas.
std::vector<double> parse_numbers(const std::string& text, std::size_t n, const char* what) {
  std::string s = text;
  for (char& c : s)
    if (c == ',') c = ' ';
  std::istringstream in(s);
  std::vector<double> v;
  std::string tok;
  while (in >> tok) {
    std::size_t used = 0;
    double x = 0.0;
    try {
      x = std::stod(tok, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != tok.size() || !std::isfinite(x))
      throw std::invalid_argument(std::string(what) + ": '" + tok + "' is not a finite number");
    v.push_back(x);
  }
  if (v.size() != n)
    throw std::invalid_argument(std::string(what) + ": expected " + std::to_string(n) + " numbers, got " +
                                std::to_string(v.size()));
  return v;
}

int run(const Options& o) {
  using namespace nudge;
  const double deg = std::numbers::pi / 180.0;
  sim::Scene scene = sim::Scene{};
  if (!o.object.empty()) {
    const auto v = parse_numbers(o.object, 3, "--object");
    scene.object_x_m = v[0];
    scene.object_y_m = v[1];
    scene.object_yaw_rad = v[2] * deg;
  }
  Pose flange_T_tool = Pose::Identity();
  flange_T_tool.translation() = Vec3(0, 0, scene.gripper.tcp_offset_m);
  const model::Model robot = model::viper850(flange_T_tool);
  physics::MujocoSlave slave(robot, physics::options_from_scene(scene));

  if (!o.dump_mjcf.empty()) {
    std::ofstream f(o.dump_mjcf);
    f << slave.mjcf();
    if (!f) throw std::runtime_error("cannot write '" + o.dump_mjcf + "'");
    std::cerr << "nudge render: MJCF (MuJoCo " << physics::mujoco_version() << ") written to " << o.dump_mjcf << "\n";
    if (o.out.empty()) return 0;
  }
  if (o.out.empty()) throw std::invalid_argument("give --out FILE.png (or --dump-mjcf FILE)");

  JointVec q = scene.q_home;
  if (!o.q.empty() && !o.q_deg.empty()) throw std::invalid_argument("give --q or --q-deg, not both");
  if (!o.q.empty()) q = Eigen::Map<const JointVec>(parse_numbers(o.q, 6, "--q").data());
  if (!o.q_deg.empty()) q = Eigen::Map<const JointVec>(parse_numbers(o.q_deg, 6, "--q-deg").data()) * deg;
  if (!model::within_limits(robot, q)) throw std::invalid_argument("joint vector outside the Viper's limits");
  const Pose object = make_pose(rot_z(scene.object_yaw_rad),
                                Vec3(scene.object_x_m, scene.object_y_m, 0.5 * scene.object.size_m.z()));
  slave.reset(q, object);
  sim::SlaveCommand hold;
  hold.close_gripper = o.close;
  const long steps = std::lround(o.settle_s / 1e-3);
  for (long k = 0; k < steps; ++k)
    if (slave.step(hold, 1e-3) == sim::SlaveStatus::kFault) throw std::runtime_error("physics fault while settling");

  physics::RenderCamera cam;
  if (!o.camera.empty()) {
    const auto v = parse_numbers(o.camera, 6, "--camera");
    cam.lookat_m = Vec3(v[0], v[1], v[2]);
    cam.distance_m = v[3];
    cam.azimuth_deg = v[4];
    cam.elevation_deg = v[5];
  }
  physics::OffscreenRenderer renderer(slave, o.width, o.height);
  physics::write_png(renderer.render(slave, o.width, o.height, cam), o.out);
  std::cerr << "nudge render: " << o.width << "x" << o.height << " (" << renderer.backend() << ") -> " << o.out
            << "\n";
  return 0;
}

}  // namespace

static nudge::app::Registrar reg{
    "render", "PNG snapshot of the MuJoCo scene (offscreen), or dump its MJCF", [](CLI::App& sub) {
      auto o = std::make_shared<Options>();
      sub.add_option("--out", o->out, "PNG file to write");
      sub.add_option("--dump-mjcf", o->dump_mjcf, "write the generated MJCF to this file");
      sub.add_option("--q", o->q, "6 joint angles (rad); default: the scene's home pose");
      sub.add_option("--q-deg", o->q_deg, "6 joint angles (deg)");
      sub.add_option("--object", o->object, "block centre and yaw: \"x_m y_m yaw_deg\"");
      sub.add_option("--camera", o->camera, "\"lookat_x lookat_y lookat_z distance azimuth_deg elevation_deg\"");
      sub.add_option("--width", o->width, "image width (px)")->check(CLI::Range(16, 1920));
      sub.add_option("--height", o->height, "image height (px)")->check(CLI::Range(16, 1080));
      sub.add_option("--settle", o->settle_s, "seconds of physics before the picture")->check(CLI::Range(0.0, 60.0));
      sub.add_flag("--close", o->close, "close the gripper (use with --settle)");
      return [o]() -> int {
        try {
          return run(*o);
        } catch (const std::exception& e) {
          std::cerr << "nudge render: " << e.what() << "\n";
          return 1;
        }
      };
    }};

#else
#include <iostream>
static nudge::app::Registrar reg{"render", "PNG snapshot of the MuJoCo scene (needs the physics module)",
                                 [](CLI::App&) {
                                   return []() -> int {
                                     std::cerr << "nudge render: this nudge was built without MuJoCo (module physics)\n";
                                     return 1;
                                   };
                                 }};
#endif
