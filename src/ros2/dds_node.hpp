#pragma once
// What the ros2 backends (slave, master device) share on the DDS side: a participant with
// one publisher and one subscriber in a partition ("" = the default one, ROS 2's).
// Non-real-time; internal to the ros2 module.
#include <dds/dds.h>

#include <cstdint>
#include <stdexcept>
#include <string>

namespace nudge::ros2::detail {

struct DdsNode {
  dds_entity_t participant = 0, publisher = 0, subscriber = 0;
};

// Throws std::runtime_error "<context>: <step>: <reason>"; a participant made before the
// failure is deleted (with its children).
inline DdsNode make_dds_node(std::uint32_t domain_id, const std::string& partition, const std::string& context) {
  DdsNode n;
  const auto fail = [&](const char* step, dds_return_t rc) {
    if (n.participant > 0) dds_delete(n.participant);
    throw std::runtime_error(context + ": " + step + ": " + dds_strretcode(rc));
  };
  n.participant = dds_create_participant(domain_id, nullptr, nullptr);
  if (n.participant < 0) fail("create participant", n.participant);
  dds_qos_t* q = dds_create_qos();
  if (!partition.empty()) {
    const char* part = partition.c_str();
    dds_qset_partition(q, 1, &part);
  }
  n.publisher = dds_create_publisher(n.participant, q, nullptr);
  n.subscriber = n.publisher < 0 ? n.publisher : dds_create_subscriber(n.participant, q, nullptr);
  dds_delete_qos(q);
  if (n.publisher < 0) fail("create publisher", n.publisher);
  if (n.subscriber < 0) fail("create subscriber", n.subscriber);
  return n;
}

}  // namespace nudge::ros2::detail
