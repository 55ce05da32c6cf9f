#pragma once
// A client of a node's ROS 2 parameter services (a component of ours, or any ROS 2 node on
// rmw_fastrtps or another RMW that follows its request/reply convention): its own participant;
// requests name the client's reply reader in related_sample_identity, and a reply counts when
// it names that reader and the request's sequence number, as rmw_fastrtps's client does. For
// `iahrl param`.

#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "iahrl/graph/params.hpp"

namespace iahrl::graph {

class ParameterClient {
 public:
  // `node`: the fully qualified node name ("/talker", "/robot/sim").
  ParameterClient(unsigned domain_id, bool localhost_only, std::string node,
                  std::chrono::milliseconds timeout = std::chrono::seconds(5));
  ~ParameterClient();
  ParameterClient(const ParameterClient&) = delete;
  ParameterClient& operator=(const ParameterClient&) = delete;

  // Every parameter name. Throws GraphError when the node does not answer.
  std::vector<std::string> list();
  // The value of `name`, or nothing when the node has no such parameter (or a type no
  // component parameter has).
  std::optional<ParamValue> get(const std::string& name);
  // Sets `name`; returns why the node refused, or nothing.
  std::optional<std::string> set(const std::string& name, const ParamValue& value);
  // Whether `name` is read-only, and the node's description and constraints of it.
  struct Description {
    bool known = false;
    bool read_only = false;
    std::string description, constraints;
  };
  Description describe(const std::string& name);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// A command-line value as a parameter value: true/false, an integer, a number, a YAML flow list
// of one of those ("[1, 2]"), else a string.
ParamValue parse_param_value(const std::string& text);
// A value for printing: "5.0", "hi", "[1, 2]".
std::string to_string(const ParamValue& v);

}  // namespace iahrl::graph
