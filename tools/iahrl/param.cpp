// iahrl param: a node's parameters through its ROS 2 parameter services.

#include <cstdio>

#include "cli.hpp"
#include "iahrl/graph/errors.hpp"
#include "iahrl/graph/param_client.hpp"
#include "iahrl/graph/transport.hpp"

namespace iahrl::cli {

namespace {

const char* type_word(const graph::ParamValue& v) {
  switch (graph::type_of(v)) {
    case graph::ParamType::kBool:
      return "Boolean";
    case graph::ParamType::kInt:
      return "Integer";
    case graph::ParamType::kDouble:
      return "Double";
    case graph::ParamType::kString:
      return "String";
    case graph::ParamType::kIntArray:
      return "Integer array";
    case graph::ParamType::kDoubleArray:
      return "Double array";
    case graph::ParamType::kStringArray:
      return "String array";
  }
  return "?";
}

}  // namespace

int param(const std::string& verb, const std::string& node, const std::vector<std::string>& rest,
          double timeout_s) {
  try {
    graph::ParameterClient client(graph::domain_id_from_env(), /*loopback_only=*/false, node,
                                  std::chrono::milliseconds(static_cast<int64_t>(timeout_s * 1e3)));
    if (verb == "list" && rest.empty()) {
      for (const std::string& n : client.list()) std::printf("  %s\n", n.c_str());
      return 0;
    }
    if (verb == "get" && rest.size() == 1) {
      const auto v = client.get(rest[0]);
      if (!v) {
        std::fprintf(stderr, "%s has no parameter '%s'\n", node.c_str(), rest[0].c_str());
        return 1;
      }
      std::printf("%s value is: %s\n", type_word(*v), graph::to_string(*v).c_str());
      return 0;
    }
    if (verb == "describe" && rest.size() == 1) {
      const auto d = client.describe(rest[0]);
      if (!d.known) {
        std::fprintf(stderr, "%s has no parameter '%s'\n", node.c_str(), rest[0].c_str());
        return 1;
      }
      std::printf("Parameter name: %s\n  Read only: %s\n  Description: %s\n  Constraints: %s\n",
                  rest[0].c_str(), d.read_only ? "true" : "false", d.description.c_str(),
                  d.constraints.c_str());
      return 0;
    }
    if (verb == "set" && rest.size() == 2) {
      if (const auto refused = client.set(rest[0], graph::parse_param_value(rest[1]))) {
        std::fprintf(stderr, "Setting parameter failed: %s\n", refused->c_str());
        return 1;
      }
      std::printf("Set parameter successful\n");
      return 0;
    }
  } catch (const graph::GraphError& e) {
    std::fprintf(stderr, "iahrl param: %s\n", e.what());
    return 1;
  }
  return 2;
}

}  // namespace iahrl::cli
