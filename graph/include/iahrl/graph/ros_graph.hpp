#pragma once
// ROS 2 graph presence (ros2_conventions.md §2): participant USER_DATA "enclave=/;", and
// ros_discovery_info listing every component as a node with its reader and writer GIDs.

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <fastdds/rtps/common/Guid.h>

namespace eprosima::fastdds::dds {
class DomainParticipant;
class DomainParticipantQos;
}  // namespace eprosima::fastdds::dds

namespace iahrl::graph {

enum class RosDistro : uint8_t { kJazzy, kHumble };  // 16-byte vs 24-byte Gid
const char* to_string(RosDistro d) noexcept;

using Guid = eprosima::fastrtps::rtps::GUID_t;

// The GID bytes of a GUID: prefix (12) + entity id (4), zero-padded to 24 for Humble.
std::vector<uint8_t> gid_bytes(const Guid& guid, RosDistro distro);

// Sets USER_DATA to "enclave=/;\0" and the participant name to the enclave, as rmw_fastrtps.
void set_ros_participant_identity(eprosima::fastdds::dds::DomainParticipantQos& qos,
                                  const std::string& enclave = "/");

// An endpoint's USER_DATA as rmw_fastrtps writes it (rmw_dds_common, Jazzy): "typehash=" + the
// type's RIHS01 hash + ";", no NUL; empty for an empty hash.
std::vector<uint8_t> type_hash_user_data(const std::string& type_hash);
// An endpoint's USER_DATA in the distro's convention: Jazzy's as above, Humble's none.
std::vector<uint8_t> endpoint_user_data(const std::string& type_hash, RosDistro distro);
// The "typehash" entry of an endpoint's USER_DATA (";"-separated key=value pairs), "" if none.
std::string type_hash_from_user_data(const std::vector<uint8_t>& user_data);

struct NodeEntities {
  std::string ns;    // "/"
  std::string name;  // "talker"
  std::vector<Guid> readers;
  std::vector<Guid> writers;
};

// Publishes ParticipantEntitiesInfo on ros_discovery_info (reliable, transient local, keep last
// 1), in the distro's Gid layout. Each publish replaces the participant's whole node list.
class DiscoveryInfoWriter {
 public:
  DiscoveryInfoWriter(eprosima::fastdds::dds::DomainParticipant* participant, RosDistro distro);
  ~DiscoveryInfoWriter();
  void publish(const std::vector<NodeEntities>& nodes);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// One participant's announcement as read from ros_discovery_info.
struct ParticipantNodes {
  std::vector<uint8_t> gid;
  std::vector<NodeEntities> nodes;
};

// Reads ros_discovery_info (keep all) and keeps the latest node list of every participant.
class DiscoveryInfoReader {
 public:
  DiscoveryInfoReader(eprosima::fastdds::dds::DomainParticipant* participant, RosDistro distro);
  ~DiscoveryInfoReader();
  std::vector<ParticipantNodes> snapshot();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace iahrl::graph
