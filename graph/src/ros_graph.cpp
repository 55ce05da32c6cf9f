#include "iahrl/graph/ros_graph.hpp"

#include <cstring>
#include <map>
#include <mutex>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "iahrl/graph/errors.hpp"
#include "rmw_dds_common/msg/participant_entities_info.hpp"
#include "rmw_dds_common_humble/msg/participant_entities_info.hpp"

namespace iahrl::graph {

namespace dds = eprosima::fastdds::dds;

const char* to_string(RosDistro d) noexcept { return d == RosDistro::kJazzy ? "jazzy" : "humble"; }

std::vector<uint8_t> gid_bytes(const Guid& guid, RosDistro distro) {
  std::vector<uint8_t> out(distro == RosDistro::kJazzy ? 16 : 24, 0);
  std::memcpy(out.data(), guid.guidPrefix.value, 12);
  std::memcpy(out.data() + 12, guid.entityId.value, 4);
  return out;
}

void set_ros_participant_identity(dds::DomainParticipantQos& qos, const std::string& enclave) {
  const std::string user_data = "enclave=" + enclave + ";";
  // with the terminating NUL, as rmw writes it
  qos.user_data().data_vec(std::vector<eprosima::fastrtps::rtps::octet>(
      user_data.c_str(), user_data.c_str() + user_data.size() + 1));
  qos.name(enclave);
}

std::vector<uint8_t> type_hash_user_data(const std::string& type_hash) {
  if (type_hash.empty()) return {};
  const std::string s = "typehash=" + type_hash + ";";
  return {s.begin(), s.end()};
}

std::vector<uint8_t> endpoint_user_data(const std::string& type_hash, RosDistro distro) {
  return distro == RosDistro::kJazzy ? type_hash_user_data(type_hash) : std::vector<uint8_t>{};
}

std::string type_hash_from_user_data(const std::vector<uint8_t>& user_data) {
  const std::string s(user_data.begin(), user_data.end());
  std::size_t pos = 0;
  while (pos < s.size()) {
    std::size_t end = s.find(';', pos);
    if (end == std::string::npos) end = s.size();
    const std::string entry = s.substr(pos, end - pos);
    const std::size_t eq = entry.find('=');
    if (eq != std::string::npos && entry.compare(0, eq, "typehash") == 0) {
      std::string value = entry.substr(eq + 1);
      while (!value.empty() && value.back() == '\0') value.pop_back();
      return value;
    }
    pos = end + 1;
  }
  return "";
}

namespace {

constexpr const char* kTopic = "ros_discovery_info";

// The two Gid layouts share one code path.
template <class Info>
struct Layout;
template <>
struct Layout<rmw_dds_common::msg::ParticipantEntitiesInfo> {
  using Node = rmw_dds_common::msg::NodeEntitiesInfo;
  using Gid = rmw_dds_common::msg::Gid;
  static const idl::TypeInfo& info() {
    return idl::MsgTraits<rmw_dds_common::msg::ParticipantEntitiesInfo>::info();
  }
};
template <>
struct Layout<rmw_dds_common_humble::msg::ParticipantEntitiesInfo> {
  using Node = rmw_dds_common_humble::msg::NodeEntitiesInfo;
  using Gid = rmw_dds_common_humble::msg::Gid;
  static const idl::TypeInfo& info() {
    return idl::MsgTraits<rmw_dds_common_humble::msg::ParticipantEntitiesInfo>::info();
  }
};

template <class Gid>
Gid to_gid(const Guid& guid, RosDistro distro) {
  Gid g;
  const auto bytes = gid_bytes(guid, distro);
  std::memcpy(g.data().data(), bytes.data(), bytes.size());
  return g;
}

template <class Gid>
Guid from_gid(const Gid& g) {
  Guid guid;
  std::memcpy(guid.guidPrefix.value, g.data().data(), 12);
  std::memcpy(guid.entityId.value, g.data().data() + 12, 4);
  return guid;
}

// The ros_discovery_info topic of this participant, with the distro's Gid layout.
dds::Topic* discovery_topic(dds::DomainParticipant* p, RosDistro distro) {
  if (dds::Topic* t = dynamic_cast<dds::Topic*>(p->lookup_topicdescription(kTopic))) return t;
  const idl::TypeInfo& type =
      distro == RosDistro::kJazzy
          ? Layout<rmw_dds_common::msg::ParticipantEntitiesInfo>::info()
          : Layout<rmw_dds_common_humble::msg::ParticipantEntitiesInfo>::info();
  dds::TypeSupport ts(type.make_type());
  if (ts.register_type(p) != ReturnCode_t::RETCODE_OK) {
    throw GraphError("cannot register the ros_discovery_info type");
  }
  dds::Topic* t = p->create_topic(kTopic, type.dds_name, dds::TOPIC_QOS_DEFAULT);
  if (!t) throw GraphError("cannot create the ros_discovery_info topic");
  return t;
}

template <class Q>
void discovery_qos(Q& q, RosDistro distro) {
  // Jazzy's rmw announces the type hash on every endpoint, ros_discovery_info's included.
  q.user_data().data_vec(endpoint_user_data(
      Layout<rmw_dds_common::msg::ParticipantEntitiesInfo>::info().type_hash, distro));
  q.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
  q.durability().kind = dds::TRANSIENT_LOCAL_DURABILITY_QOS;
  q.data_sharing().off();
  q.endpoint().history_memory_policy =
      eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
}

}  // namespace

struct DiscoveryInfoWriter::Impl {
  dds::DomainParticipant* participant = nullptr;
  RosDistro distro = RosDistro::kJazzy;
  dds::Publisher* publisher = nullptr;
  dds::DataWriter* writer = nullptr;

  template <class Info>
  void publish(const std::vector<NodeEntities>& nodes) {
    using L = Layout<Info>;
    Info msg;
    msg.gid(to_gid<typename L::Gid>(participant->guid(), distro));
    for (const NodeEntities& n : nodes) {
      typename L::Node node;
      node.node_namespace(n.ns);
      node.node_name(n.name);
      for (const Guid& g : n.readers)
        node.reader_gid_seq().push_back(to_gid<typename L::Gid>(g, distro));
      for (const Guid& g : n.writers)
        node.writer_gid_seq().push_back(to_gid<typename L::Gid>(g, distro));
      msg.node_entities_info_seq().push_back(std::move(node));
    }
    writer->write(&msg);
  }
};

DiscoveryInfoWriter::DiscoveryInfoWriter(dds::DomainParticipant* participant, RosDistro distro)
    : impl_(std::make_unique<Impl>()) {
  impl_->participant = participant;
  impl_->distro = distro;
  dds::Topic* topic = discovery_topic(participant, distro);
  impl_->publisher = participant->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
  dds::DataWriterQos q = dds::DATAWRITER_QOS_DEFAULT;
  discovery_qos(q, distro);
  q.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = 1;
  impl_->writer = impl_->publisher->create_datawriter(topic, q);
  if (!impl_->writer) throw GraphError("cannot create the ros_discovery_info writer");
}

DiscoveryInfoWriter::~DiscoveryInfoWriter() {
  impl_->publisher->delete_datawriter(impl_->writer);
  impl_->participant->delete_publisher(impl_->publisher);
}

void DiscoveryInfoWriter::publish(const std::vector<NodeEntities>& nodes) {
  if (impl_->distro == RosDistro::kJazzy) {
    impl_->publish<rmw_dds_common::msg::ParticipantEntitiesInfo>(nodes);
  } else {
    impl_->publish<rmw_dds_common_humble::msg::ParticipantEntitiesInfo>(nodes);
  }
}

struct DiscoveryInfoReader::Impl {
  dds::DomainParticipant* participant = nullptr;
  RosDistro distro = RosDistro::kJazzy;
  dds::Subscriber* subscriber = nullptr;
  dds::DataReader* reader = nullptr;
  std::map<std::string, std::vector<NodeEntities>> latest;  // key: gid bytes

  template <class Info>
  void drain() {
    Info msg;
    dds::SampleInfo si;
    while (reader->take_next_sample(&msg, &si) == ReturnCode_t::RETCODE_OK) {
      if (!si.valid_data) continue;
      std::string gid(msg.gid().data().begin(), msg.gid().data().end());
      std::vector<NodeEntities> nodes;
      for (const auto& n : msg.node_entities_info_seq()) {
        NodeEntities e{n.node_namespace().to_string(), n.node_name().to_string(), {}, {}};
        for (const auto& g : n.reader_gid_seq()) e.readers.push_back(from_gid(g));
        for (const auto& g : n.writer_gid_seq()) e.writers.push_back(from_gid(g));
        nodes.push_back(std::move(e));
      }
      latest[gid] = std::move(nodes);
    }
  }
};

DiscoveryInfoReader::DiscoveryInfoReader(dds::DomainParticipant* participant, RosDistro distro)
    : impl_(std::make_unique<Impl>()) {
  impl_->participant = participant;
  impl_->distro = distro;
  dds::Topic* topic = discovery_topic(participant, distro);
  impl_->subscriber = participant->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  dds::DataReaderQos q = dds::DATAREADER_QOS_DEFAULT;
  discovery_qos(q, distro);
  q.history().kind = dds::KEEP_ALL_HISTORY_QOS;
  impl_->reader = impl_->subscriber->create_datareader(topic, q);
  if (!impl_->reader) throw GraphError("cannot create the ros_discovery_info reader");
}

DiscoveryInfoReader::~DiscoveryInfoReader() {
  impl_->subscriber->delete_datareader(impl_->reader);
  impl_->participant->delete_subscriber(impl_->subscriber);
}

std::vector<ParticipantNodes> DiscoveryInfoReader::snapshot() {
  if (impl_->distro == RosDistro::kJazzy) {
    impl_->drain<rmw_dds_common::msg::ParticipantEntitiesInfo>();
  } else {
    impl_->drain<rmw_dds_common_humble::msg::ParticipantEntitiesInfo>();
  }
  std::vector<ParticipantNodes> out;
  for (const auto& [gid, nodes] : impl_->latest) {
    out.push_back({std::vector<uint8_t>(gid.begin(), gid.end()), nodes});
  }
  return out;
}

}  // namespace iahrl::graph
