#pragma once
// A container: one DomainParticipant, an executor, and the components loaded into it.
// The exception boundary (STYLE 11): construction and every callback are caught and reported
// with the component's name; by default the container then stops with exit code 1.

#include <cstdint>
#include <memory>
#include <optional>
#include <set>
#include <string>

#include "iahrl/graph/bringup.hpp"
#include "iahrl/graph/component.hpp"
#include "iahrl/graph/loader.hpp"
#include "iahrl/graph/ros_graph.hpp"
#include "iahrl/graph/security.hpp"

namespace eprosima::fastdds::dds {
class DomainParticipant;
}

namespace iahrl::graph {

struct ContainerOptions {
  std::string name = "container";
  uint32_t domain_id = 0;
  RosDistro distro = RosDistro::kJazzy;
  bool localhost_only = false;  // true: loopback only; false: the environment's discovery
  int threads = 1;
  Wake wake = Wake::kEager;  // how a post wakes the executor's threads (see Executor)
  OnError on_error = OnError::kShutdown;
  bool use_sim_time = false;
  // Each component's ROS 2 parameter services (list, describe, get, get_types, set,
  // set_atomically; see param_server.hpp) and the container's /parameter_events writer.
  bool parameter_services = true;
  // Topics that cross containers: their endpoints use data sharing (no serialization between
  // processes; one aligned copy a side, see Loan); all others keep it off (zero-copy inside
  // the process on Fast DDS 2.9).
  std::set<std::string> shared_topics;
  // The shared-memory transport (UDPv4 always). A container that may be killed and started
  // again (`respawn` in a bringup) leaves it out: Fast DDS 2.9's peers then sometimes never
  // reach the restarted process through the port it reopens (tests/sim/abort_test.sh).
  bool shared_memory = true;
  // The container's ROS 2 enclave, and its DDS Security settings: unset, from the
  // ROS_SECURITY_* variables (iahrl/graph/security.hpp). The participant runs as, and advertises
  // in its user data, the enclave whose files it uses (SecurityOptions::enclave): unset, that is
  // ROS_SECURITY_ENCLAVE_OVERRIDE's when set (as rcl), else this one. A secure container keeps data
  // sharing off on every topic (Fast DDS refuses it with security).
  std::string enclave = "/";
  std::optional<SecurityOptions> security;
};

class Container {
 public:
  // Creates the participant and starts the executor. Throws GraphError.
  Container(ContainerOptions options, PluginIndex index);
  ~Container();  // stops, destroys components, then every DDS entity and the participant
  Container(const Container&) = delete;
  Container& operator=(const Container&) = delete;

  // Loads `spec.plugin` and constructs it. Throws PluginError, ParameterError, or GraphError
  // wrapping what the constructor threw, naming the component.
  void add(const ComponentSpec& spec);

  // While held, no timer of any component fires (its ticks are skipped). run_components() holds
  // them while it loads a bringup's components, so a component's timer never acts on a
  // half-loaded container (a simulator's first step published before the controller that must
  // answer it subscribed).
  void hold_timers(bool held);

  // Blocks until stop() is called, a component requests shutdown or fails (on_error: shutdown).
  // Returns the exit code.
  int spin();
  // Asks spin() to return `exit_code` (any thread, also from a signal-watching thread).
  void stop(int exit_code = 0);
  bool stopped() const;
  int exit_code() const;

  // Components that failed so far ("name (plugin): what"), for reports.
  std::vector<std::string> failures() const;

  const ContainerOptions& options() const;
  eprosima::fastdds::dds::DomainParticipant* participant() const;

  // A context for code that is not a loaded component (tests, tools): its endpoints, timers and
  // callbacks run on this container's executor like a component named `name`.
  Context& make_context(const std::string& name, const std::string& ns = "/");

 private:
  // The destructor's work; also where the constructor fails after the participant exists (its
  // listener, the readers' and the entities point into impl_, which would go with the throw).
  void shut_down();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Runs one container of a bringup in this process: builds it, adds its components, stops on
// SIGINT/SIGTERM. Prints a failure line "iahrl-container-failed: <component> (<plugin>): <what>"
// on stderr when a component fails. Returns the exit code.
int run_container(const Bringup& bringup, const std::string& container_name,
                  const PluginIndex& index);

// The same for components given in code (tools such as `iahrl bag record`).
int run_components(const ContainerOptions& options, const std::vector<ComponentSpec>& components,
                   const PluginIndex& index);

}  // namespace iahrl::graph
