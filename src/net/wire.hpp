#pragma once
// Internal to src/net (and the raw-CDR fuzz target): the conversion between the IDL types
// Cyclone's deserializer fills (idlc-generated nudge_msgs.h) and the plain C++ messages.
// from_wire never fails; the receiver then rejects non-finite or out-of-range content
// with net::invalid_reason() (messages.hpp).
#include "nudge/net/messages.hpp"
#include "nudge_msgs.h"

namespace nudge::net::wire {

void to_ros_time(builtin_interfaces_msg_dds__Time_& t);
void to_wire(const CommandMsg& m, nudge_msgs_msg_dds__OperatorCommand_& w);
void from_wire(const nudge_msgs_msg_dds__OperatorCommand_& w, CommandMsg& m);
void to_wire(const StateMsg& m, nudge_msgs_msg_dds__SlaveState_& w);
void from_wire(const nudge_msgs_msg_dds__SlaveState_& w, StateMsg& m);
extern char kEmptyFrame[];

}  // namespace nudge::net::wire
