#pragma once
// A participant that watches a live domain: every writer and reader DDS discovery reports, and
// every node ros_discovery_info announces (ours and ROS 2's). The base of `iahrl node|topic`.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "iahrl/graph/ros_graph.hpp"

namespace eprosima::fastdds::dds {
class DomainParticipant;
}

namespace iahrl::graph {

struct DiscoveredEndpoint {
  std::string dds_topic;  // "rt/chatter"
  std::string dds_type;   // "std_msgs::msg::dds_::String_"
  Guid guid;
  bool writer = false;
  bool reliable = false;
  bool transient_local = false;
};

class GraphProbe {
 public:
  // Throws GraphError when the participant cannot be created.
  GraphProbe(uint32_t domain_id, bool localhost_only, RosDistro distro);
  ~GraphProbe();
  GraphProbe(const GraphProbe&) = delete;
  GraphProbe& operator=(const GraphProbe&) = delete;

  std::vector<DiscoveredEndpoint> endpoints() const;  // currently alive, other participants
  std::vector<ParticipantNodes> nodes();
  eprosima::fastdds::dds::DomainParticipant* participant() const;

 private:
  void shut_down();  // the destructor's work; also where the constructor fails
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace iahrl::graph
