#pragma once
// ROS 2 names: validation, resolution against a namespace and node name, remapping, and the
// DDS names rmw_fastrtps gives them (ros2_conventions.md §1).

#include <map>
#include <string>
#include <string_view>

namespace iahrl::graph {

using Remaps = std::map<std::string, std::string>;  // fully qualified name -> replacement

// Empty when `name` is a valid ROS 2 topic name (absolute, relative or ~/private), else why not.
std::string topic_name_problem(std::string_view name);

// Empty when `ns` is a valid absolute namespace ("/", "/a/b"), else why not.
std::string namespace_problem(std::string_view ns);

// Empty when `node` is a valid node name ([A-Za-z_][A-Za-z0-9_]*), else why not.
std::string node_name_problem(std::string_view node);

// The fully qualified name: "~/x" -> ns/node/x, "x" -> ns/x, "/x" stays; then `remaps` applies.
// Throws GraphError for an invalid name.
std::string resolve_topic(std::string_view name, std::string_view ns, std::string_view node,
                          const Remaps& remaps = {});

// "/ns" + "node" -> "/ns/node".
std::string node_fqn(std::string_view ns, std::string_view node);

// DDS topic of a ROS topic: "/sim/ego" -> "rt/sim/ego".
std::string dds_topic(std::string_view ros_topic);

// ROS topic of a DDS topic, or empty when it is not a ROS topic ("rt/x" -> "/x").
std::string ros_topic(std::string_view dds_topic);

// DDS type name of a ROS type ("pkg/msg/T" -> "pkg::msg::dds_::T_"); a name that is not of that
// form is returned unchanged (it is taken to be a DDS type name already).
std::string dds_type(std::string_view ros_type);

// ROS type of a DDS type name ("pkg::msg::dds_::T_" -> "pkg/msg/T"), else the name unchanged.
std::string ros_type(std::string_view dds_type);

}  // namespace iahrl::graph
