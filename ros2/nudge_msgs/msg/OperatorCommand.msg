# nudge's operator command: master -> slave, topic /nudge/operator_command (DDS rt/nudge/operator_command),
# 1 kHz, best effort, volatile, keep last 1. Docs: docs/distributed.md, docs/ros2.md.
# Frames: the master device's frame ("master"); units in the names or the comments.

std_msgs/Header header        # stamp: master wall clock at send (ROS time); frame_id "master"
int64 send_steady_ns          # master steady clock at send (echoed back for round trips)
uint64 session                # random per master run; a new one restarts sequencing
uint64 sequence_number        # +1 per master tick
float64[6] handle_x           # x_M, master frame [x y z rx ry rz] (m, rad)
float64[6] handle_xd          # xdot_M (m/s, rad/s)
geometry_msgs/Twist handle_twist  # = xdot_M as a ROS twist, for ROS tools
uint8 lambda_dof              # k: the number of operator directions
float64[6] operator_lambda    # lambda computed by the master (informational; first lambda_dof used)
bool clutch
bool close_gripper
float64[6] energy_in_j        # time-domain passivity, per master axis: energy that entered the channel at the master port (J)
uint64 state_sequence_echo    # last slave state accepted
uint8 handover                # 0 none, 1 release the link (exit), 2 take over a silent link
uint32 link_alarms            # alarm bits of the master's side (net::LinkAlarm)
# Protocol 2 on. A receiver refuses (and counts) a sample of another protocol_version; a
# sample of protocol 1 (no such fields) does not deserialize and is counted as invalid.
uint32 protocol_version       # net::kProtocolVersion
uint64 arm_fingerprint        # sim::arm_identity of the sender's arm (0: not checked)
uint8[128] arm_name           # its description (UTF-8, NUL-terminated), for the refusal message
