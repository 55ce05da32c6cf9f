#pragma once
// Participant transport setups. Every participant iahrl creates uses one of them. Each puts UDPv4
// behind a guard that registers every destination with Fast DDS's statistics bookkeeping before
// its first send (Debian's Fast DDS 2.9.1 aborts on a locator never registered, which two ROS 2
// peers on rmw_cyclonedds_cpp sharing a multicast locator cause), and makes UDP sends
// non-blocking (a send that would block is a lost datagram). transport.cpp says why.

#include <cstdint>
#include <string>
#include <vector>

namespace eprosima::fastdds::dds {
class DomainParticipantQos;
}

namespace iahrl::graph {

// Restricts a participant to this host: no builtin transports; shared memory plus UDPv4
// whitelisted to 127.0.0.1; discovery by unicast to localhost (an explicit metatraffic unicast
// locator replaces the default multicast one), so nothing is ever sent to the LAN.
// `shared_memory: false` leaves SHM out (short-lived tools: Fast DDS 2.9 leaves /dev/shm port
// files behind when a process that opened a peer's port exits soon after).
void make_localhost_only(eprosima::fastdds::dds::DomainParticipantQos& qos,
                         bool shared_memory = true);

// Fast DDS's builtin transports (shared memory, UDPv4 on every interface) with a 16 MiB
// shared-memory segment, so large samples stay on shared memory between processes
// (`shared_memory: false`: UDPv4 alone).
void make_default_transports(eprosima::fastdds::dds::DomainParticipantQos& qos,
                             bool shared_memory = true);

// How far a participant looks for others, as ROS 2's variables say.
enum class DiscoveryRange {
  kSubnet,     // SUBNET (the default): multicast discovery on every interface
  kLocalhost,  // Jazzy's LOCALHOST: no multicast, announced to this host's loopback (and the
               // static peers) only; every interface listens, so a host that names this one as
               // its static peer reaches it, and so do SUBNET participants on this host
  kLoopback,   // Humble's ROS_LOCALHOST_ONLY=1 and a bringup's `localhost_only: true`: UDP on
               // 127.0.0.1 alone, nothing sent to or heard from another host (tests use it)
  kOff,        // OFF: no participant of another process or host (the participant's own
               // endpoints still match each other)
};
struct Discovery {
  DiscoveryRange range = DiscoveryRange::kSubnet;
  // Addresses (IPv4 or host names) announced to by unicast besides the range's own discovery;
  // used with kSubnet and kLocalhost, ignored (with a warning) with kLoopback and kOff.
  std::vector<std::string> static_peers;
};

// ROS_AUTOMATIC_DISCOVERY_RANGE (SUBNET, LOCALHOST, OFF; SYSTEM_DEFAULT and unset: SUBNET),
// ROS_STATIC_PEERS ("a;b", blanks trimmed) and ROS_LOCALHOST_ONLY=1, which wins (as in rcl), as
// kLoopback. Throws GraphError for a range it does not know.
Discovery discovery_from_env();

// The discovery of a participant whose bringup (or caller) may insist on loopback: with
// `loopback_only` kLoopback (or OFF, when the environment says so: stricter still), else the
// environment's.
Discovery discovery_for(bool loopback_only);

// Transports and discovery locators for `d` on `domain_id` (kLoopback is make_localhost_only).
// Static peers that are not IPv4 addresses are resolved here; one that does not resolve throws
// GraphError naming it.
void make_transports(eprosima::fastdds::dds::DomainParticipantQos& qos, const Discovery& d,
                     uint32_t domain_id, bool shared_memory = true);

// ROS_DOMAIN_ID when set and valid, else 0. Throws GraphError for a malformed value.
unsigned domain_id_from_env();

}  // namespace iahrl::graph
