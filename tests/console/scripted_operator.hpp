#pragma once
// A closed-loop scripted operator for the console tests: reads the state message the page
// would show (tool and block poses, the operator directions n_i, the axis map, λ ranges,
// gripper) and returns the browser's master axes, like web/console/test/e2e.mjs does with
// keys. Stages: above the block -> down to it -> close -> (grasped) lift; a missed grasp
// reopens and approaches again. Uses only the state JSON, so it checks what the page gets.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "nudge/console/protocol.hpp"

namespace nudge::console::testing {

class ScriptedOperator {
 public:
  enum class Stage { kAbove, kDown, kClose, kLift };

  // t_s: the caller's clock (s). Returns the input to send.
  InputMsg step(const nlohmann::json& s, double t_s) {
    using Eigen::Matrix3d;
    using Eigen::Vector3d;
    InputMsg in;
    in.seq = seq_++;
    const auto pose = [](const nlohmann::json& a, Vector3d& p, Matrix3d& R) {
      p = Vector3d(a[0], a[1], a[2]);
      R = Eigen::Quaterniond(double(a[6]), double(a[3]), double(a[4]), double(a[5])).normalized().toRotationMatrix();
    };
    Vector3d p, o;
    Matrix3d R, Ro;
    pose(s["tool"], p, R);
    pose(s["object"], o, Ro);
    const bool grasped = s["grip"]["grasped"].get<bool>();
    const double opening = s["grip"]["opening"].get<double>();

    // Wanted gripper orientation: Z_G down, X_G along the block's y axis (sign nearest).
    const Vector3d yO = Ro.col(1);
    const double sgn = R.col(0).dot(yO) >= 0 ? 1.0 : -1.0;
    Vector3d xT(yO.x() * sgn, yO.y() * sgn, 0.0);
    xT.normalize();
    const Vector3d zT(0, 0, -1), yT = zT.cross(xT);
    Matrix3d Rt;
    Rt << xT, yT, zT;
    const Eigen::AngleAxisd aa(Rt * R.transpose());
    const Vector3d ang = aa.angle() * aa.axis();

    Vector3d goal;
    if (stage_ == Stage::kAbove) goal = o + Vector3d(0, 0, 0.10);
    else if (stage_ == Stage::kDown || stage_ == Stage::kClose) goal = o - Vector3d(0, 0, 0.003);
    else goal = Vector3d(p.x(), p.y(), lift_z_);
    const Vector3d e = goal - p;
    const double eh = std::hypot(e.x(), e.y());
    open_max_ = std::max(open_max_, opening);
    // One transition per sample: the next stage's test needs the next stage's goal.
    if (stage_ == Stage::kAbove && e.norm() < 0.015 && ang.norm() < 0.12) stage_ = Stage::kDown;
    else if (stage_ == Stage::kDown && eh < 0.003 && std::abs(e.z()) < 0.007 && ang.norm() < 0.12) {
      stage_ = Stage::kClose;
      closed_at_ = t_s;
      close_ = true;
    }
    if (stage_ == Stage::kClose) {
      if (grasped) {
        stage_ = Stage::kLift;
        lift_z_ = p.z() + 0.12;
      } else if (t_s - closed_at_ > 1.5) {  // missed: open and approach again
        if (close_) ++misses_;
        close_ = false;
        if (opening > 0.9 * open_max_) stage_ = Stage::kAbove;
      }
      in.gripper_close = close_;
      return in;  // hands off the axes while the fingers close
    }
    in.gripper_close = close_;

    // λ by least squares over the translational n_i; a (nearly) pure rotation such as n2,
    // the roll about s, takes the rotation error about its axis (as the e2e operator).
    Eigen::Matrix<double, 6, 1> u;
    u << gain_m_ * e, gain_rad_ * ang;
    const auto& dirs = s["dirs"];
    const int k = static_cast<int>(dirs.size());
    Eigen::MatrixXd N(6, k);
    for (int i = 0; i < k; ++i)
      for (int r = 0; r < 6; ++r) N(r, i) = dirs[i][r].get<double>();
    Eigen::VectorXi rot(k);
    Eigen::MatrixXd Nt = N.topRows<3>();
    for (int i = 0; i < k; ++i) {
      rot[i] = N.col(i).head<3>().norm() < 0.02 * N.col(i).tail<3>().norm();
      if (rot[i]) Nt.col(i).setZero();
    }
    Eigen::MatrixXd A = Nt.transpose() * Nt;
    A.diagonal().array() += 1e-6;
    Eigen::VectorXd lam = A.ldlt().solve(Nt.transpose() * u.head<3>());
    for (int i = 0; i < k; ++i)
      if (rot[i]) lam[i] = N.col(i).tail<3>().dot(u.tail<3>()) / N.col(i).tail<3>().squaredNorm();
    for (int i = 0; i < k; ++i) {
      const int axis = s["axis_map"][i][0].get<int>();
      const double sign = s["axis_map"][i][1].get<double>();
      const double lmax = s["lambda_max"][i].get<double>();
      if (axis < 0 || axis >= 6 || !(lmax > 0)) continue;
      in.axes[static_cast<std::size_t>(axis)] = std::clamp(sign * lam[i] / lmax, -1.0, 1.0);
    }
    return in;
  }

  Stage stage() const { return stage_; }
  int misses() const { return misses_; }

 private:
  Stage stage_ = Stage::kAbove;
  double gain_m_ = 2.5, gain_rad_ = 1.5;  // 1/s: wanted speed per error
  double closed_at_ = 0.0, lift_z_ = 0.0, open_max_ = 0.0;  // widest opening seen
  bool close_ = false;
  int misses_ = 0;
  std::uint64_t seq_ = 0;
};

}  // namespace nudge::console::testing
