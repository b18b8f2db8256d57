#pragma once
// Internal to src/net (and the raw-CDR fuzz target): the conversion between the IDL types
// Cyclone's deserializer fills (idlc-generated from ros2/nudge_msgs/msg/*.msg) and the plain C++ messages.
// from_wire never fails; the receiver then rejects non-finite or out-of-range content
// with net::invalid_reason() (messages.hpp).
#include <dds/dds.h>

#include "nudge/net/messages.hpp"
#include "nudge_msgs/msg/OperatorCommand.h"
#include "nudge_msgs/msg/SlaveState.h"

struct ddsi_serdata;

namespace nudge::net::wire {

void to_ros_time(builtin_interfaces_msg_dds__Time_& t);
void to_wire(const CommandMsg& m, nudge_msgs_msg_dds__OperatorCommand_& w);
void from_wire(const nudge_msgs_msg_dds__OperatorCommand_& w, CommandMsg& m);
void to_wire(const StateMsg& m, nudge_msgs_msg_dds__SlaveState_& w);
void from_wire(const nudge_msgs_msg_dds__SlaveState_& w, StateMsg& m);
extern char kEmptyFrame[];

// A received serialized sample (from dds_takecdr, or built from raw bytes) into the IDL
// struct `sample` (zero-initialised here; on success free its contents with
// dds_sample_free(sample, desc, DDS_FREE_CONTENTS)). Returns nullptr, or why it was refused.
//
// Only the XCDR1 encapsulations (CDR_BE, CDR_LE) are accepted — what Cyclone and ROS 2
// write for these final types. Cyclone 0.10.2 validates a sample against the XCDR version
// its header claims but deserializes it with the type's, so a sample claiming XCDR2
// (e.g. CDR2_LE, 0x0007) that is shorter than its XCDR1 layout passes validation and is
// then read past its end (heap over-read found by fuzz/fuzz_net_cdr.cpp; the input is kept
// in fuzz/regressions/net_cdr/).
const char* to_sample(const ddsi_serdata* sd, const dds_topic_descriptor_t* desc, void* sample, std::size_t sample_size);

}  // namespace nudge::net::wire
