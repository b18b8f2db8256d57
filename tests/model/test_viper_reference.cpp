// nudge's Viper S850 against ViSP 3.5's vpViper850, through the committed fixture
// tests/fixtures/model/viper850_visp.json (made by gen_viper850_reference.cpp).
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "nudge/model/robots.hpp"

inline constexpr int kViperDof = 6;  // the 6-joint Viper S850 these tests drive

using namespace nudge;
using namespace nudge::model;

namespace {

nlohmann::json load_fixture() {
  const std::string path = std::string(NUDGE_SOURCE_DIR) + "/tests/fixtures/model/viper850_visp.json";
  std::ifstream f(path);
  if (!f) throw std::runtime_error("missing fixture " + path);
  return nlohmann::json::parse(f);
}

template <int R, int C>
Eigen::Matrix<double, R, C> row_major(const nlohmann::json& a) {
  EXPECT_EQ(a.size(), static_cast<std::size_t>(R * C));
  Eigen::Matrix<double, R, C> m;
  for (int r = 0; r < R; ++r)
    for (int c = 0; c < C; ++c) m(r, c) = a.at(static_cast<std::size_t>(r * C + c)).get<double>();
  return m;
}

}  // namespace

TEST(Viper850Visp, FixtureHasEnoughSamplesAndMatchingLimits) {
  const nlohmann::json fx = load_fixture();
  EXPECT_EQ(fx.at("twist_order").get<std::string>(), "[v; w]");
  EXPECT_GE(fx.at("samples").size(), 200u);
  const Model m = viper850();
  for (int i = 0; i < kViperDof; ++i) {
    EXPECT_NEAR(fx["q_limits_rad"]["min"][i].get<double>(), m.q_min[i], 1e-12) << "joint " << i + 1;
    EXPECT_NEAR(fx["q_limits_rad"]["max"][i].get<double>(), m.q_max[i], 1e-12) << "joint " << i + 1;
  }
}

TEST(Viper850Visp, ForwardKinematicsAndJacobiansMatchVisp) {
  const nlohmann::json fx = load_fixture();
  // A non-identity tool must not change anything at the flange frame.
  Pose tool = Pose::Identity();
  tool.translate(Vec3(0.02, 0.01, 0.2));
  tool.rotate(Eigen::AngleAxisd(0.7, Vec3(0.2, -1, 0.4).normalized()));
  const Model m = viper850(tool);
  double worst_fk = 0, worst_jb = 0, worst_jl = 0;
  for (const auto& s : fx.at("samples")) {
    JointVec q = JointVec::Zero();
    for (int i = 0; i < kViperDof; ++i) q[i] = s.at("q").at(i).get<double>();
    const Eigen::Matrix4d f_M_e = row_major<4, 4>(s.at("fMe"));
    const Mat6 f_J_e = row_major<6, 6>(s.at("fJe"));
    const Mat6 e_J_e = row_major<6, 6>(s.at("eJe"));
    Data d;
    forward_kinematics(m, q, d);
    Jacobian jb, jl;
    jacobian_base(m, d, Frame::kFlange, jb);
    jacobian_local(m, d, Frame::kFlange, jl);
    const double e_fk = (d.base_T_flange.matrix() - f_M_e).cwiseAbs().maxCoeff();
    const double e_jb = (jb.leftCols<6>() - f_J_e).cwiseAbs().maxCoeff();
    const double e_jl = (jl.leftCols<6>() - e_J_e).cwiseAbs().maxCoeff();
    EXPECT_LT(e_fk, 1e-9) << "q = " << q.transpose();
    EXPECT_LT(e_jb, 1e-9) << "q = " << q.transpose();
    EXPECT_LT(e_jl, 1e-9) << "q = " << q.transpose();
    worst_fk = std::max(worst_fk, e_fk);
    worst_jb = std::max(worst_jb, e_jb);
    worst_jl = std::max(worst_jl, e_jl);
  }
  RecordProperty("worst_fk", std::to_string(worst_fk));
  RecordProperty("worst_jacobian_base", std::to_string(worst_jb));
  RecordProperty("worst_jacobian_local", std::to_string(worst_jl));
}
