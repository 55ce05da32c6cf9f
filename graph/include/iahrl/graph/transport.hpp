#pragma once
// Participant transport setups. Every participant iahrl creates uses one of them. Each puts UDPv4
// behind a guard that registers every destination with Fast DDS's statistics bookkeeping before
// its first send (Debian's Fast DDS 2.9.1 aborts on a locator never registered, which two ROS 2
// peers on rmw_cyclonedds_cpp sharing a multicast locator cause), and makes UDP sends
// non-blocking (a send that would block is a lost datagram). transport.cpp says why.

#include <string>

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

// UDPv4 only (no shared memory), on every interface: for short-lived tools.
void make_udp_only(eprosima::fastdds::dds::DomainParticipantQos& qos);

// True when the environment asks for localhost-only discovery, as ROS 2 does:
// ROS_LOCALHOST_ONLY=1 (Humble) or ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST (Jazzy).
bool localhost_only_from_env();

// ROS_DOMAIN_ID when set and valid, else 0. Throws GraphError for a malformed value.
unsigned domain_id_from_env();

}  // namespace iahrl::graph
