#pragma once
// The ROS 2 parameter services of one component, on rmw_fastrtps's wire conventions (Jazzy's
// default RMW): for node /ns/name, the requests of service S arrive on "rq/ns/name/SRequest" and
// the replies leave on "rr/ns/name/SReply" (types rcl_interfaces::srv::dds_::S_Request_ and
// S_Response_, reliable, volatile, keep last 10), for S in list_parameters, describe_parameters,
// get_parameters, get_parameter_types, set_parameters and set_parameters_atomically. A client
// writes its request with related_sample_identity.writer_guid = its reply reader; the reply
// carries related_sample_identity = (that reader, the request's sequence number), so a client
// can pair them. Requests are answered on the component's executor group, so a live
// parameter's callback never runs concurrently with the component's other callbacks. Not for
// component code: the container builds one per component.

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "iahrl/graph/params.hpp"
#include "iahrl/graph/ros_graph.hpp"

namespace eprosima::fastdds::dds {
class Publisher;
class Subscriber;
class Topic;
}  // namespace eprosima::fastdds::dds

namespace iahrl::idl {
struct TypeInfo;
}

namespace rcl_interfaces::msg {
class ParameterEvent;
class ParameterValue;
}  // namespace rcl_interfaces::msg

namespace iahrl::graph {

// rcl_interfaces/msg/ParameterType of a parameter type.
uint8_t ros_parameter_type(ParamType t) noexcept;
// A value as rcl_interfaces/msg/ParameterValue, and back (nothing for PARAMETER_NOT_SET and
// byte or bool arrays, which no component parameter has).
rcl_interfaces::msg::ParameterValue to_ros(const ParamValue& v);
std::optional<ParamValue> from_ros(const rcl_interfaces::msg::ParameterValue& v);

// The names under `prefixes` to `depth` dots below them (0: all), and their prefixes, as
// rclcpp's list_parameters answers.
struct ParameterListing {
  std::vector<std::string> names, prefixes;
};
ParameterListing list_parameters(const std::vector<std::string>& names,
                                 const std::vector<std::string>& prefixes, uint64_t depth);

class ParameterServer {
 public:
  struct Hooks {
    // The DDS topic `dds_name` of `type`, registered and created on first use.
    std::function<eprosima::fastdds::dds::Topic*(const std::string&, const idl::TypeInfo&)> topic;
    // Runs a task on the component's executor group.
    std::function<void(std::function<void()>)> post;
    // Publishes on /parameter_events.
    std::function<void(const rcl_interfaces::msg::ParameterEvent&)> publish_event;
  };
  ParameterServer(eprosima::fastdds::dds::Publisher* publisher,
                  eprosima::fastdds::dds::Subscriber* subscriber, std::string node_fqn,
                  Parameters& params, RosDistro distro, Hooks hooks);
  ~ParameterServer();
  ParameterServer(const ParameterServer&) = delete;
  ParameterServer& operator=(const ParameterServer&) = delete;

  const std::vector<Guid>& readers() const;
  const std::vector<Guid>& writers() const;
  // Publishes the declared parameters as a ParameterEvent's new_parameters (as rclcpp does when
  // a node declares them).
  void announce();
  // Stops answering (before the component is destroyed).
  void close();

 private:
  void shut_down();  // the destructor's work; also where the constructor fails
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace iahrl::graph
