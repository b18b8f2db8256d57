#include "nudge/console/state_view.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <vector>

namespace nudge::console {

using nlohmann::json;

namespace {

json pose_json(const Pose& p) {
  const Eigen::Quaterniond q(p.linear());
  const Vec3 t = p.translation();
  return json::array({t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()});
}
json vec3_json(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }
double finite_or_zero(double v) { return std::isfinite(v) ? v : 0.0; }

}  // namespace

StateView::StateView(ViewOptions options, model::Model model) : opt_(std::move(options)), model_(std::move(model)) {}

void StateView::set_condition(const control::Condition& c) {
  cond_ = c;
  task_ = control::task_for(opt_.control, c);
}

std::string StateView::state_json(const runtime::LoopSnapshot& s, const ViewInputs& in) {
  const JointVec q = s.q.allFinite() ? s.q : opt_.scene.q_home;
  model::forward_kinematics(model_, q, fk_);

  json origins = json::array({json::array({0.0, 0.0, 0.0})});
  json axes = json::array();
  for (const auto& f : fk_.base_T_joint) {
    origins.push_back(vec3_json(f.translation()));
    axes.push_back(vec3_json(f.linear().col(2)));
  }
  origins.push_back(vec3_json(fk_.base_T_flange.translation()));

  // Operator directions n_i in the base frame (as the controller's task sees them).
  control::TaskOutput task;
  task_->set_hold(s.object_grasped);
  task_->evaluate(control::TaskInput{fk_.base_T_tool, s.base_T_object}, task);
  const Mat3 R = fk_.base_T_tool.linear();
  const int k = static_cast<int>(task.basis.cols());
  const bool shared = cond_.involvement == control::Involvement::kShared;
  const control::CouplingParams& cp = opt_.control.coupling(cond_);
  const control::AxisMap map = control::axis_map_for(opt_.control, cond_);
  const bool vv = cond_.coupling == control::CouplingMode::kVelocityVelocity;
  json dirs = json::array(), lambda = json::array(), cues = json::array(), lmax = json::array(),
       labels = json::array();
  static const char* kShared[] = {"n1", "n2", "n3", "n4", "n5", "n6"};
  static const char* kTele[] = {"vx", "vy", "vz", "ωx", "ωy", "ωz"};
  for (int i = 0; i < k; ++i) {
    const Vec3 v = R * task.basis.col(i).head<3>(), w = R * task.basis.col(i).tail<3>();
    dirs.push_back(json::array({v.x(), v.y(), v.z(), w.x(), w.y(), w.z()}));
    lambda.push_back(finite_or_zero(s.lambda[static_cast<std::size_t>(i)]));
    cues.push_back(finite_or_zero(s.cues[static_cast<std::size_t>(i)]));
    const int axis = map.axis[static_cast<std::size_t>(i)];
    const bool rot = axis >= 3;
    const double full = vv ? (rot ? opt_.rate_rad_s : opt_.rate_m_s) : (rot ? opt_.range_rad : opt_.range_m);
    lmax.push_back(cp.k_lambda[static_cast<std::size_t>(i)] * full);
    labels.push_back(shared ? kShared[i] : kTele[i]);
  }
  json amap = json::array();
  for (int i = 0; i < k; ++i)
    amap.push_back({map.axis[static_cast<std::size_t>(i)], map.sign[static_cast<std::size_t>(i)]});
  json limits = json::array();
  const double qth = opt_.control.common.cost.q_threshold_rad;
  for (int i = 0; i < model_.nq; ++i) {
    const double up = (q[i] - (model_.q_max[i] - qth)) / qth, lo = ((model_.q_min[i] + qth) - q[i]) / qth;
    limits.push_back(std::clamp(std::max(up, lo), 0.0, 1.0));
  }
  const Vec3 d_vec = s.base_T_object.translation() - fk_.base_T_tool.translation();
  // The extra term (table proximity with the physics slave), evaluated here for the view.
  double extra = 0.0;
  if (in.extra_cost) {
    JointVec g = JointVec::Zero();
    extra = finite_or_zero(in.extra_cost->evaluate(q, g));
  }

  const std::string cond_label = control::to_string(cond_);
  json trial;
  const auto m = in.meter ? in.meter->result() : TrialMetricsResult{};
  trial["phase"] = in.study ? to_string(in.study->phase()) : (in.recording ? "recording" : "free");
  trial["time"] = m.time_s;
  trial["length"] = m.length_m;
  trial["angle"] = m.angle_rad;
  trial["started"] = in.meter && in.meter->started();
  json study = nullptr;
  if (in.study) {
    const StudySession& st = *in.study;
    study = {{"subject", st.subject()},      {"order", st.order()},
             {"index", st.condition_index()}, {"rep", st.repetition()},
             {"reps", st.repetitions()},      {"phase", to_string(st.phase())},
             {"condition", st.current_condition()}, {"message", st.message()},
             {"error", in.error}};
  } else {
    study = {{"subject", ""}, {"order", json::array()}, {"index", 0}, {"rep", 0}, {"reps", 0},
             {"phase", "none"}, {"condition", cond_label},
             {"message", "No study folder (--out DIR): free operation."}, {"error", in.error}};
  }
  json j{{"type", "state"},
         {"seq", ++seq_},
         {"t", s.t_ns * 1e-9},
         {"tick", s.tick},
         {"mode", runtime::to_string(s.mode)},
         {"stall", runtime::to_string(s.stall_reason)},
         {"stopped_by", in.stopped_by},
         {"cond", cond_label},
         {"shared", shared},
         {"q", std::vector<double>(q.data(), q.data() + model_.nq)},
         {"origins", origins},
         {"axes", axes},
         {"tool", pose_json(fk_.base_T_tool)},
         {"object", pose_json(s.base_T_object)},
         {"grip", {{"opening", s.gripper_opening_m}, {"close", s.close_gripper}, {"closed", s.gripper_closed},
                   {"grasped", s.object_grasped}}},
         {"d", d_vec.norm()},
         {"dirs", dirs},
         {"lambda", lambda},
         {"lambda_max", lmax},
         {"labels", labels},
         {"axis_map", amap},
         {"cues", cues},
         {"H", finite_or_zero(s.cost)},
         {"extra_cost", extra},
         {"limits", limits},
         {"clutch", s.master.clutch},
         {"master", std::vector<double>(s.master.x.data(), s.master.x.data() + 6)},
         {"wrench", std::vector<double>(s.master_wrench.data(), s.master_wrench.data() + 6)},
         {"task_status", static_cast<int>(s.task_status)},
         {"overruns", s.counters.overruns},
         {"watchdog_trips", s.counters.watchdog_trips},
         {"trial", trial},
         {"study", study}};
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string StateView::scene_json(std::string_view slave_name, bool extra_cost, bool extra_cost_in_loop,
                                  int repetitions) const {
  const auto& g = opt_.scene.gripper;
  json conds = json::array();
  for (const auto& c : control::kPaperConditions) conds.push_back(control::to_string(c));
  json j{{"type", "scene"},
         {"object_size", vec3_json(opt_.scene.object.size_m)},
         {"object_rest", pose_json(sim::object_rest_pose(opt_.scene))},
         {"lift_height_m", opt_.scene.lift_height_m},
         {"gripper", {{"tcp_offset_m", g.tcp_offset_m}, {"finger_length_m", g.finger_length_m},
                      {"finger_width_m", g.finger_width_m}, {"finger_thickness_m", g.finger_thickness_m},
                      {"max_opening_m", g.max_opening_m}}},
         {"robot", model_.name},
         {"slave", std::string(slave_name)},
         {"extra_cost", extra_cost},
         {"extra_cost_in_loop", extra_cost_in_loop},
         {"repetitions", repetitions},
         {"conditions", conds}};
  return j.dump();
}

}  // namespace nudge::console
