#include "iahrl/testing/harness.hpp"

#include <yaml-cpp/yaml.h>

#include "iahrl/graph/loader.hpp"
#include "iahrl/testing/isolation.hpp"

namespace iahrl::testing {

graph::Parameters parameters(const std::string& yaml, const std::string& where) {
  graph::Parameters p;
  p.set_map(YAML::Load(yaml), where);
  return p;
}

void ComponentHarness::start(const HarnessOptions& options) {
  inboxes_.clear();
  context_ = nullptr;
  container_.reset();
  graph::ContainerOptions o;
  o.name = "harness_container";
  o.domain_id = test_domain();
  o.localhost_only = true;
  o.threads = options.threads;
  o.on_error = options.on_error;
  o.use_sim_time = options.use_sim_time;
  container_ = std::make_unique<graph::Container>(o, graph::PluginIndex::load_default());
}

void ComponentHarness::load(const std::string& plugin, const std::string& name,
                            const std::string& params, const std::string& ns,
                            const graph::Remaps& remaps) {
  graph::ComponentSpec spec;
  spec.plugin = plugin;
  spec.name = name;
  spec.ns = ns;
  spec.params = parameters(params, "params of " + name);
  spec.remaps = remaps;
  spec.location = "test '" + name + "'";
  container_->add(spec);
}

graph::Context& ComponentHarness::context() {
  if (!context_) context_ = &container_->make_context("harness");
  return *context_;
}

}  // namespace iahrl::testing
