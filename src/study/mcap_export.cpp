// Simulated trials as MCAP: log rows -> TickRecords, and a study's logs -> one file per trial.
#include "nudge/study/mcap_export.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "nudge/mcap/tick_fill.hpp"
#include "nudge/mcap/writer.hpp"
#include "nudge/sim/operator.hpp"
#include "nudge/sim/robot.hpp"
#include "nudge/sim/scene.hpp"

namespace nudge::study {

namespace fs = std::filesystem;

void fill_from_trial_row(const sim::LogRow& row, int nq, double dt_s, mcap::TickRecord& out) noexcept {
  out.tick = static_cast<std::uint64_t>(std::llround(row.t / dt_s));
  out.t_ns = std::llround(row.t * 1e9);
  out.period_ns = std::llround(dt_s * 1e9);
  out.n_joints = std::clamp(nq, 0, kMaxDof);
  for (std::size_t j = 0; j < static_cast<std::size_t>(kMaxDof); ++j) {
    out.q_rad[j] = row.q[j];
    out.qd_command_rad_s[j] = row.qd_cmd[j];
  }
  Vec6 x;
  for (int j = 0; j < 6; ++j) {
    const auto k = static_cast<std::size_t>(j);
    x[j] = row.x_m[j];
    out.master_x[k] = row.x_m[j];
    out.master_twist[k] = row.xd_m[j];
    out.master_wrench[k] = row.tau_master[j];
    out.hand_wrench[k] = row.tau_hand[j];
    out.lambda[k] = row.lambda[j];
    out.cues[k] = row.cues[j];
  }
  mcap::master_pose(x, out.master_p_m, out.master_q_wxyz);
  for (std::size_t j = 0; j < 3; ++j) {
    out.base_p_tool_m[j] = row.tool_p[j];
    out.base_p_object_m[j] = row.obj_p[j];
  }
  for (std::size_t j = 0; j < 4; ++j) out.base_q_tool_wxyz[j] = row.tool_quat[j];
  out.base_q_object_wxyz.fill(std::numeric_limits<double>::quiet_NaN());  // not in the log
  out.cost_H = row.cost_h;
  out.distance_m = row.distance_m;
  out.gripper_opening_m = row.opening_m;
  out.close_gripper = static_cast<std::uint8_t>(row.close_cmd != 0);
  out.object_grasped = static_cast<std::uint8_t>(row.grasped != 0);
  out.clutch = static_cast<std::uint8_t>(row.clutch != 0);
  out.trial_phase = row.phase;
  out.trial_event = row.event;
  out.task_error_rad = row.task_error_rad;
}

mcap::Ros2ChannelOptions trial_log_channel_options() {
  mcap::Ros2ChannelOptions o;
  o.joint_velocity = false;
  o.trial = true;
  o.guidance_unavailable = {"operator_dof", "mode",           "step_result",   "slave_status", "task_status",
                            "guard_flags",  "gripper_closed", "table_contact", "compute_s"};
  return o;
}

std::map<std::string, std::string> trial_channel_metadata() {
  std::string phases, events;
  for (int p = 0; p <= static_cast<int>(sim::OperatorPhase::kLift); ++p) {
    if (p > 0) phases += ',';
    phases += sim::to_string(static_cast<sim::OperatorPhase>(p));
  }
  for (std::int32_t e = sim::kEvNone; e <= sim::kEvHeld; ++e) {
    if (e > sim::kEvNone) events += ',';
    events += e == sim::kEvNone ? "none" : sim::event_name(e);  // "" in the log
  }
  return {{"phases", phases}, {"events", events}};
}

std::vector<std::string> joint_names(const model::Model& robot) {
  std::vector<std::string> names;
  for (int i = 0; i < robot.nq; ++i) {
    const std::string& n = robot.joints[static_cast<std::size_t>(i)].name;
    names.push_back(n.empty() ? "joint" + std::to_string(i + 1) : n);
  }
  return names;
}

namespace {

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error(p.string() + ": cannot read");
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A JSON value as a metadata string: strings as they are, everything else as JSON.
std::string meta_value(const nlohmann::json& v) { return v.is_string() ? v.get<std::string>() : v.dump(); }

// The study's arm and control period: from config.yaml (when the study has one and it loads)
// or the defaults, used only when its description is protocol.json's robot; otherwise
// joint<i> names (a URDF arm whose file is not in the folder).
struct StudyRobot {
  std::vector<std::string> names;  // empty: joint<i>
  int nq = 0;
  double dt_s = 0.001;
};

StudyRobot study_robot(const fs::path& dir, const nlohmann::json& protocol, std::vector<std::string>& warnings) {
  StudyRobot r;
  sim::TrialConfig cfg = sim::default_trial_config();
  if (fs::exists(dir / "config.yaml")) {
    try {
      cfg = sim::load_trial_config((dir / "config.yaml").string());
    } catch (const std::exception& e) {
      warnings.push_back((dir / "config.yaml").string() + " not used (" + e.what() +
                         "): the default control period; joint names joint<i>");
      r.dt_s = cfg.control.common.dt_s;
      return r;
    }
  }
  r.dt_s = cfg.control.common.dt_s;
  const std::string want = protocol.value("robot", nlohmann::json::object()).value("name", "");
  if (cfg.scene.robot.describe() != want) {
    warnings.push_back("the study's robot (" + want + ") is not its configuration's: joint names joint<i>");
    return r;
  }
  try {
    const model::Model robot = sim::scene_robot(cfg.scene);
    r.names = joint_names(robot);
    r.nq = robot.nq;
  } catch (const std::exception& e) {
    warnings.push_back(std::string("the study's robot cannot be built (") + e.what() + "): joint names joint<i>");
  }
  return r;
}

McapExportFile export_one(const fs::path& log_path, const fs::path& out_path, const StudyRobot& robot,
                          const std::map<std::string, std::string>& study_meta,
                          const std::vector<std::pair<std::string, std::string>>& attachments,
                          const fs::path& record_path, mcap::Compression compression) {
  const sim::TrialLog log = sim::read_log_csv(log_path.string());  // throws "PATH:LINE: ..."
  std::vector<std::string> names = robot.names;
  if (names.empty())
    for (int i = 1; i <= log.nq; ++i) names.push_back("joint" + std::to_string(i));
  if (static_cast<int>(names.size()) != log.nq)
    throw std::runtime_error(log_path.string() + ":1: " + std::to_string(log.nq) + " joints, the study's robot has " +
                             std::to_string(names.size()));
  std::map<std::string, std::string> trial_meta{{"stem", log_path.stem().string()}, {"log", log_path.string()}};
  if (log.rows.size() > 1) {
    const double step_s = log.rows[1].t - log.rows[0].t;
    trial_meta["log_decimation"] = std::to_string(std::llround(step_s / robot.dt_s));
  }
  trial_meta["dt_s"] = nlohmann::json(robot.dt_s).dump();
  if (fs::exists(record_path)) {
    const nlohmann::json rec = nlohmann::json::parse(read_text(record_path), nullptr, false);
    if (rec.is_object())
      for (const auto& [k, v] : rec.items()) trial_meta[k] = meta_value(v);
  }

  // A hidden temporary in the same folder, renamed once complete: never a partial .mcap.
  std::string tmp_name = ".";
  tmp_name += out_path.filename().string();
  tmp_name += '.';
  tmp_name += std::to_string(::getpid());  // two exports into one folder never share it
  tmp_name += ".tmp";
  const fs::path tmp = out_path.parent_path() / tmp_name;
  McapExportFile f{log_path, out_path, log.rows.size(), 0, 0};
  try {
    mcap::WriterOptions wo;
    wo.compression = compression;
    mcap::Writer w(tmp, wo);
    std::vector<mcap::RecordChannel> channels =
        mcap::ros2_channels(names, trial_log_channel_options(), trial_channel_metadata());
    std::vector<std::uint16_t> ids;
    std::map<std::string, std::uint16_t> schemas;
    for (const auto& c : channels) {
      auto it = schemas.find(c.schema_name);
      if (it == schemas.end()) it = schemas.emplace(c.schema_name, w.add_schema(c.schema_name, c.schema_encoding, c.schema_data)).first;
      ids.push_back(w.add_channel(it->second, c.topic, c.message_encoding, c.metadata));
    }
    w.add_metadata("nudge_study", study_meta);
    w.add_metadata("nudge_trial", trial_meta);
    for (const auto& [name, text] : attachments) w.add_attachment(name, name.ends_with(".json") ? "application/json" : "application/yaml", 0, 0, text);
    mcap::TickRecord tick;
    std::vector<std::uint8_t> buf;
    for (const sim::LogRow& row : log.rows) {
      fill_from_trial_row(row, log.nq, robot.dt_s, tick);
      const auto t = static_cast<std::uint64_t>(tick.t_ns);
      for (std::size_t i = 0; i < channels.size(); ++i) {
        buf.clear();
        if (channels[i].encode(tick, buf)) w.write_message(ids[i], t, t, buf);
      }
    }
    const mcap::WriterStats st = w.close();
    f.messages = st.message_count;
    f.bytes = st.bytes_written;
    fs::rename(tmp, out_path);
  } catch (const std::exception& e) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw std::runtime_error(out_path.string() + ": not written: " + e.what());
  }
  return f;
}

}  // namespace

McapExportResult export_study_mcap(const fs::path& dir, const McapExportOptions& options) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) throw std::runtime_error(dir.string() + ": no such folder");
  if (!fs::is_directory(dir, ec)) throw std::runtime_error(dir.string() + ": not a folder");
  const fs::path protocol_path = dir / "protocol.json";
  if (!fs::exists(protocol_path))
    throw std::runtime_error(protocol_path.string() + ": missing (not a study folder: `nudge study` writes it)");
  const std::string protocol_text = read_text(protocol_path);
  const nlohmann::json protocol = nlohmann::json::parse(protocol_text, nullptr, false);
  if (protocol.is_discarded() || !protocol.is_object())
    throw std::runtime_error(protocol_path.string() + ": not a valid JSON object");
  const fs::path logs = dir / "logs";
  std::vector<fs::path> csvs;
  if (fs::is_directory(logs, ec))
    for (const auto& e : fs::directory_iterator(logs))
      if (e.is_regular_file() && e.path().extension() == ".csv") csvs.push_back(e.path());
  if (csvs.empty())
    throw std::runtime_error(logs.string() +
                             ": no trial logs (*.csv): the study was run without them (--no-logs); run it "
                             "again with logs to export it");
  std::sort(csvs.begin(), csvs.end());

  McapExportResult result;
  result.out_dir = options.out_dir.empty() ? dir / "mcap" : options.out_dir;
  if (fs::exists(result.out_dir, ec) && !fs::is_directory(result.out_dir, ec))
    throw std::runtime_error(result.out_dir.string() + ": exists and is not a folder (--out names a folder)");
  fs::create_directories(result.out_dir, ec);
  if (ec) throw std::runtime_error(result.out_dir.string() + ": cannot create the folder: " + ec.message());

  const StudyRobot robot = study_robot(dir, protocol, result.warnings);
  std::map<std::string, std::string> study_meta{{"study", fs::absolute(dir).lexically_normal().string()}};
  for (const char* key : {"format", "kind", "seed", "repetitions", "order", "slave", "population", "config"})
    if (protocol.contains(key)) study_meta[key] = meta_value(protocol[key]);
  if (protocol.contains("robot")) study_meta["robot"] = meta_value(protocol["robot"].value("name", nlohmann::json("?")));
  if (protocol.contains("subjects") && protocol["subjects"].is_array())
    study_meta["subjects"] = std::to_string(protocol["subjects"].size());
  std::vector<std::pair<std::string, std::string>> attachments{{"protocol.json", protocol_text}};
  if (fs::exists(dir / "config.yaml")) attachments.emplace_back("config.yaml", read_text(dir / "config.yaml"));

  for (const fs::path& csv : csvs)
    result.files.push_back(export_one(csv, result.out_dir / (csv.stem().string() + ".mcap"), robot, study_meta,
                                      attachments, dir / "trials" / (csv.stem().string() + ".json"),
                                      options.compression));
  return result;
}

}  // namespace nudge::study
