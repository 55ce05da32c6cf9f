#pragma once
// Bringup files (YAML): which containers to start, which components they hold, with which
// parameters and remaps. Parsed and validated completely before anything starts; every problem
// becomes one "file:line:col: message" line.
//
//   domain_id: 0            # optional; default ROS_DOMAIN_ID, else 0
//   ros_distro: jazzy       # jazzy (16-byte Gid, default) | humble (24-byte Gid)
//   localhost_only: false   # optional; true: loopback only; else the environment's discovery
//   use_sim_time: false     # optional default for every container
//   containers:
//     - name: driving
//       threads: 1          # optional
//       wake: eager         # optional: eager | lazy (threads > 1; see executor.hpp)
//       on_error: shutdown  # optional: shutdown (non-zero exit) | continue
//       use_sim_time: false # optional
//       parameter_services: true  # optional: each component's ROS 2 parameter services
//       replicas: 4         # optional: containers driving_0 .. driving_3 (or --set
//       driving.replicas=N),
//                           # each component in the namespace /driving_<i> (its relative topic
//                           # names move there, absolute ones are shared), and in its params
//                           # $(replica), $(replica * K + B) and $(replicas) replaced (in any
//                           # container: one without replicas is replica 0 of 1)
//       components:
//         - plugin: sim::SumoBridge
//           name: sim
//           namespace: /                    # optional
//           params_file: sim.params.yaml    # optional, ROS 2 parameter-file format
//           params: {task: four_way}        # optional, override the file
//           remap: {/control/command: /ctl/command}

#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "iahrl/graph/executor.hpp"
#include "iahrl/graph/naming.hpp"
#include "iahrl/graph/params.hpp"
#include "iahrl/graph/ros_graph.hpp"

namespace iahrl::graph {

class PluginIndex;

enum class OnError : uint8_t { kShutdown, kContinue };

struct ComponentSpec {
  std::string plugin;
  std::string name;
  std::string ns = "/";
  Parameters params;
  Remaps remaps;
  std::string location;           // "file:line:col" of the entry
  int replica = 0, replicas = 1;  // which copy of its container (`replicas`), of how many
  // Every parameter the component declares when constructed, in its order, with the value in
  // effect: the component's default unless the params file, the entry or an override sets it
  // (filled by load_bringup's describing construction, so a parameter a component reads only
  // later, in a callback, is not among them; what `iahrl graph FILE --params` prints).
  std::vector<std::pair<std::string, ParamValue>> effective;
};

struct ContainerSpec {
  std::string name;
  int threads = 1;
  Wake wake = Wake::kEager;
  OnError on_error = OnError::kShutdown;
  bool use_sim_time = false;
  bool parameter_services = true;
  // `iahrl launch` starts the container again when it fails (exits non-zero or is killed), after
  // respawn_delay_s, at most respawn_max_retries times (-1: no bound), as launch_ros's respawn.
  bool respawn = false;
  double respawn_delay_s = 0.0;
  int respawn_max_retries = -1;
  // The container's ROS 2 enclave: its participant's name, and with DDS Security on
  // (ROS_SECURITY_ENABLE=true) the keystore directory of its identity and permissions.
  std::string enclave = "/";
  std::vector<ComponentSpec> components;
  // The transports, decided for every container in one place (load_bringup; see there why a
  // respawned container's differ): topics whose endpoints are in other containers, none of them
  // respawned, cross by data sharing; the shared-memory transport is on unless `respawn`.
  std::set<std::string> shared_topics;
  bool shared_memory = true;
  std::string location;
};

struct Endpoint {
  std::string topic;  // resolved ROS name
  std::string type;   // ROS type "pkg/msg/T"
  bool publisher;
  std::string container;
  std::string component;  // instance fqn
  std::string written;    // the name as the component wrote it ("~/input", "chatter")
  std::string location;   // "file:line:col" of the component's entry
};

struct Bringup {
  std::string file;
  uint32_t domain_id = 0;
  RosDistro distro = RosDistro::kJazzy;
  bool localhost_only = false;  // true: loopback only (ContainerOptions::localhost_only)
  std::vector<ContainerSpec> containers;
  std::vector<Endpoint> endpoints;  // filled by validation (describe pass)
};

// "component.param=value" overrides from the command line. A component's name sets the
// parameter in every component of that name (each replica's); its fully qualified name
// ("/driving_1/sim") in one. "$(replica...)" in a value is substituted per component, as in the
// file (a container without replicas is replica 0 of 1). "container.replicas=N" sets a
// container's replica count.
struct Override {
  std::string component;
  std::string param;
  std::string value;  // YAML scalar text
};
// Parses "a.b.c=v" (component "a", parameter "b.c"). Throws BringupError when malformed.
Override parse_override(const std::string& text);

// Reads, checks and describes a bringup: YAML shape and types, duplicate names, unknown
// plugins, parameter files, overrides, and then (loading each plugin and constructing it with a
// describing context) missing required parameters, parameters a component does not declare, and
// topics whose type differs between endpoints. Throws BringupError listing every problem.
Bringup load_bringup(const std::string& file, const std::vector<Override>& overrides,
                     const PluginIndex& index);

// Every component's effective parameters (ComponentSpec::effective) as a ROS 2 parameter file,
// the format `ros2 param dump` writes and params_file reads: one entry per node's fully qualified
// name, `ros__parameters` under it, a dotted name as nested maps; strings double-quoted and
// doubles with a decimal point, so that reading the file back gives every value its type. Throws
// GraphError for a parameter with both a value and parameters under it (a.b beside a), which a
// parameter file cannot hold.
std::string to_param_file(const Bringup& bringup);

// Graphviz: components as boxes (clustered by container), topics as ellipses, edges writer ->
// topic -> reader.
std::string to_dot(const Bringup& bringup);

}  // namespace iahrl::graph
