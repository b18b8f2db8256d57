# nudge's slave state: slave -> master, topic /nudge/slave_state (DDS rt/nudge/slave_state),
# 1 kHz, best effort, volatile, keep last 1. Docs: docs/distributed.md, docs/ros2.md.
# Frames: poses in the robot base frame ("base"); cues in the operator's directions.

std_msgs/Header header        # stamp: slave wall clock at send (ROS time); frame_id "base"
int64 send_steady_ns          # slave steady clock at send
uint64 session
uint64 sequence_number
uint64 command_sequence_echo  # last operator command accepted
int64 command_stamp_echo_ns   # its send_steady_ns (master clock), for round trips
int64 command_hold_ns         # time it spent at the slave before this send
float64[7] q                  # rad (entries from the arm's number of joints on: 0; nudge's kMaxDof = 7)
float64[7] qd                 # rad/s (measured)
float64[7] qd_command         # rad/s (after the CommandGuard)
float64 gripper_opening_m
bool gripper_closed
bool object_grasped
geometry_msgs/Pose base_pose_tool    # the gripper frame F_G in the base frame
geometry_msgs/Pose base_pose_object  # the object in the base frame
uint8 cue_dof                 # k
float64[6] cues               # f_i = -grad H(q)^T J_G^-1 n_i (lambda space)
float64[36] operator_basis    # n_1..n_k (tool frame), column-major 6 x k
float64[6] cue_wrench         # f mapped to the master axes, scaled by the cue gain (N, Nm)
float64 cost                  # H(q)
uint8 link_state              # 0 waiting for fresh commands (stopped), 1 following
uint8 step_result             # control::StepResult
uint32 guard_flags            # control::CommandGuard flags
float64[6] energy_in_j        # time-domain passivity, per master axis: energy that entered the channel at the slave port (J)
uint64 commander_session      # the master session whose commands the slave accepts (0: none)
uint32 link_alarms            # alarm bits of the slave's side (net::LinkAlarm)
# Protocol 2 on. A receiver refuses (and counts) a sample of another protocol_version; a
# sample of protocol 1 (no such fields) does not deserialize and is counted as invalid.
uint32 protocol_version       # net::kProtocolVersion
uint64 arm_fingerprint        # sim::arm_identity of the sender's arm (0: not checked)
uint8[128] arm_name           # its description (UTF-8, NUL-terminated), for the refusal message
