#include "iahrl/graph/probe.hpp"

#include <map>
#include <mutex>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

#include "iahrl/graph/errors.hpp"
#include "iahrl/graph/security.hpp"
#include "iahrl/graph/transport.hpp"

namespace iahrl::graph {

namespace dds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;

struct GraphProbe::Impl : dds::DomainParticipantListener {
  mutable std::mutex mutex;
  std::map<Guid, DiscoveredEndpoint> endpoints;
  dds::DomainParticipant* participant = nullptr;
  std::unique_ptr<DiscoveryInfoReader> nodes;

  template <class Info>
  void update(const Info& info, bool removed, bool writer) {
    DiscoveredEndpoint e;
    e.dds_topic = info.topicName().to_string();
    e.dds_type = info.typeName().to_string();
    e.guid = info.guid();
    e.writer = writer;
    e.reliable = info.m_qos.m_reliability.kind == dds::RELIABLE_RELIABILITY_QOS;
    e.transient_local = info.m_qos.m_durability.kind == dds::TRANSIENT_LOCAL_DURABILITY_QOS;
    std::lock_guard lock(mutex);
    if (removed) {
      endpoints.erase(e.guid);
    } else {
      endpoints[e.guid] = e;
    }
  }

  void on_publisher_discovery(dds::DomainParticipant*, rtps::WriterDiscoveryInfo&& info) override {
    update(info.info, info.status == rtps::WriterDiscoveryInfo::REMOVED_WRITER, true);
  }
  void on_subscriber_discovery(dds::DomainParticipant*, rtps::ReaderDiscoveryInfo&& info) override {
    update(info.info, info.status == rtps::ReaderDiscoveryInfo::REMOVED_READER, false);
  }
};

GraphProbe::GraphProbe(uint32_t domain_id, bool localhost_only, RosDistro distro)
    : impl_(std::make_unique<Impl>()) {
  dds::DomainParticipantQos q = dds::PARTICIPANT_QOS_DEFAULT;
  set_ros_participant(q, security_from_env());  // the enclave "/" or the override
  // No shared memory: a probe is short-lived (see make_localhost_only).
  make_transports(q, discovery_for(localhost_only), domain_id, /*shared_memory=*/false);
  dds::StatusMask mask = dds::StatusMask::none();
  impl_->participant = dds::DomainParticipantFactory::get_instance()->create_participant(
      domain_id, q, impl_.get(), mask);
  if (!impl_->participant) {
    throw GraphError("cannot create a participant on domain " + std::to_string(domain_id));
  }
  try {
    impl_->nodes = std::make_unique<DiscoveryInfoReader>(impl_->participant, distro);
  } catch (...) {  // e.g. permissions that deny ros_discovery_info: the listener is impl_
    shut_down();
    throw;
  }
}

GraphProbe::~GraphProbe() { shut_down(); }

void GraphProbe::shut_down() {
  impl_->nodes.reset();
  impl_->participant->set_listener(nullptr);
  impl_->participant->delete_contained_entities();
  dds::DomainParticipantFactory::get_instance()->delete_participant(impl_->participant);
}

std::vector<DiscoveredEndpoint> GraphProbe::endpoints() const {
  std::lock_guard lock(impl_->mutex);
  std::vector<DiscoveredEndpoint> out;
  for (const auto& [g, e] : impl_->endpoints) out.push_back(e);
  return out;
}

std::vector<ParticipantNodes> GraphProbe::nodes() { return impl_->nodes->snapshot(); }

dds::DomainParticipant* GraphProbe::participant() const { return impl_->participant; }

}  // namespace iahrl::graph
