#include "cyclone_peer.hpp"

#include <cstdio>
#include <cstring>
#include <deque>
#include <map>
#include <stdexcept>
#include <thread>

#include <dds/dds.h>

#include "cyclone_types.hpp"  // generated: kCycloneTypes[] = {ros name, descriptor}
#include "iahrl/testing/isolation.hpp"

namespace iahrl::testing {

struct CyclonePeer::Impl {
  dds_entity_t domain = 0;
  dds_entity_t participant = 0;
  // Descriptors re-registered under the ROS 2 DDS type name, and the storage of those names.
  std::deque<std::string> names;
  std::deque<dds_topic_descriptor_t> descriptors;
  std::map<std::string, std::size_t> sizes;
  std::map<int32_t, std::size_t> reader_sizes;

  const dds_topic_descriptor_t* find(const std::string& ros_type) const {
    for (const auto& t : kCycloneTypes) {
      if (ros_type == t.ros_name) return t.descriptor;
    }
    throw std::runtime_error("cyclone peer: no Cyclone type for " + ros_type);
  }

  // The same type with m_typename replaced; the XTypes metadata (which names the IDL type) is
  // dropped so matching is by name only, as with rmw_fastrtps.
  const dds_topic_descriptor_t* renamed(const std::string& ros_type, const std::string& dds_type) {
    const dds_topic_descriptor_t* d = find(ros_type);
    names.push_back(dds_type);
    descriptors.push_back(
        dds_topic_descriptor_t{d->m_size,
                               d->m_align,
                               d->m_flagset & ~uint32_t{DDS_TOPIC_XTYPES_METADATA},
                               d->m_nkeys,
                               names.back().c_str(),
                               d->m_keys,
                               d->m_nops,
                               d->m_ops,
                               d->m_meta,
                               {nullptr, 0},
                               {nullptr, 0},
                               d->restrict_data_representation});
    return &descriptors.back();
  }

  dds_entity_t topic(const std::string& ros_type, const std::string& dds_type,
                     const std::string& name) {
    const dds_entity_t t =
        dds_create_topic(participant, renamed(ros_type, dds_type), name.c_str(), nullptr, nullptr);
    if (t < 0) throw std::runtime_error("cyclone peer: cannot create topic " + name);
    return t;
  }

  // Reliable XCDR1 endpoints, as ROS 2 peers use; volatile keep-last 10 unless told otherwise.
  static dds_qos_t* qos(dds_durability_kind_t durability = DDS_DURABILITY_VOLATILE,
                        dds_history_kind_t history = DDS_HISTORY_KEEP_LAST, int32_t depth = 10,
                        CycloneReliability reliability = CycloneReliability::kReliable) {
    dds_qos_t* q = dds_create_qos();
    dds_qset_reliability(q,
                         reliability == CycloneReliability::kReliable ? DDS_RELIABILITY_RELIABLE
                                                                      : DDS_RELIABILITY_BEST_EFFORT,
                         DDS_SECS(1));
    dds_qset_durability(q, durability);
    dds_qset_history(q, history, depth);
    const dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
    dds_qset_data_representation(q, 1, &xcdr1);
    return q;
  }

  // A ros_discovery_info writer or reader (Jazzy layout; reliable, transient local, keep last 1,
  // as rmw participants use). Throws when Cyclone refuses it.
  dds_entity_t discovery_info_endpoint(bool writer) {
    const dds_entity_t t =
        topic("rmw_dds_common/msg/ParticipantEntitiesInfo",
              "rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_", "ros_discovery_info");
    dds_qos_t* q = qos(DDS_DURABILITY_TRANSIENT_LOCAL, DDS_HISTORY_KEEP_LAST, 1);
    const dds_entity_t e = writer ? dds_create_writer(participant, t, q, nullptr)
                                  : dds_create_reader(participant, t, q, nullptr);
    dds_delete_qos(q);
    if (e < 0) {
      throw std::runtime_error(std::string("cyclone peer: cannot ") + (writer ? "write" : "read") +
                               " ros_discovery_info");
    }
    return e;
  }
};

CyclonePeer::CyclonePeer(uint32_t domain, CycloneNetwork network)
    : impl_(std::make_unique<Impl>()) {
  // An explicit configuration ignores CYCLONEDDS_URI, so the test does not depend on the
  // caller's environment; an empty domain element is Cyclone's default configuration.
  const std::string id = std::to_string(domain);
  std::string config;
  switch (network) {
    case CycloneNetwork::kLoopback:
      config = cyclone_loopback_config(domain);
      break;
    case CycloneNetwork::kDefault:
      config = "<CycloneDDS><Domain id=\"" + id + "\"/></CycloneDDS>";
      break;
    case CycloneNetwork::kRos2:
      config = "<CycloneDDS><Domain id=\"" + id +
               "\"><Discovery><ParticipantIndex>auto</ParticipantIndex>"
               "<MaxAutoParticipantIndex>32</MaxAutoParticipantIndex></Discovery></Domain>"
               "</CycloneDDS>";
      break;
  }
  impl_->domain = dds_create_domain(domain, config.c_str());
  if (impl_->domain < 0) throw std::runtime_error("cyclone peer: cannot create domain");
  impl_->participant = dds_create_participant(domain, nullptr, nullptr);
  if (impl_->participant < 0) throw std::runtime_error("cyclone peer: cannot create participant");
}

CyclonePeer::~CyclonePeer() {
  dds_delete(impl_->participant);
  dds_delete(impl_->domain);
}

std::size_t CyclonePeer::c_size(const std::string& ros_type) const {
  return impl_->find(ros_type)->m_size;
}

int32_t CyclonePeer::create_reader(const std::string& ros_type, const std::string& dds_type,
                                   const std::string& topic, CycloneReliability reliability) {
  dds_qos_t* q = Impl::qos(DDS_DURABILITY_VOLATILE, DDS_HISTORY_KEEP_LAST, 10, reliability);
  const dds_entity_t r =
      dds_create_reader(impl_->participant, impl_->topic(ros_type, dds_type, topic), q, nullptr);
  dds_delete_qos(q);
  if (r < 0) throw std::runtime_error("cyclone peer: cannot create reader on " + topic);
  impl_->reader_sizes[r] = c_size(ros_type);
  return r;
}

int32_t CyclonePeer::create_writer(const std::string& ros_type, const std::string& dds_type,
                                   const std::string& topic, CycloneReliability reliability,
                                   bool transient_local) {
  dds_qos_t* q =
      Impl::qos(transient_local ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE,
                DDS_HISTORY_KEEP_LAST, 10, reliability);
  const dds_entity_t w =
      dds_create_writer(impl_->participant, impl_->topic(ros_type, dds_type, topic), q, nullptr);
  dds_delete_qos(q);
  if (w < 0) throw std::runtime_error("cyclone peer: cannot create writer on " + topic);
  return w;
}

bool CyclonePeer::take(int32_t reader, std::vector<uint64_t>& out,
                       std::chrono::milliseconds timeout) {
  const std::size_t size = impl_->reader_sizes.at(reader);
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    void* samples[1] = {nullptr};
    dds_sample_info_t info;
    const dds_return_t n = dds_take(reader, samples, &info, 1, 1);
    if (n > 0) {
      const bool valid = info.valid_data;
      if (valid) {
        out.assign((size + 7) / 8, 0);
        std::memcpy(out.data(), samples[0], size);
      }
      dds_return_loan(reader, samples, n);
      if (valid) return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return false;
}

uint32_t CyclonePeer::matched_readers(int32_t writer) const {
  dds_publication_matched_status_t s;
  if (dds_get_publication_matched_status(writer, &s) < 0) return 0;
  return s.current_count;
}

void CyclonePeer::write(int32_t writer, const void* sample) {
  if (dds_write(writer, sample) < 0) throw std::runtime_error("cyclone peer: write failed");
}

namespace {

// Decodes one ParticipantEntitiesInfo of either layout (the C types differ in the Gid size).
template <class Info>
CycloneParticipantInfo decode(const Info& msg) {
  constexpr std::size_t n = sizeof(msg.gid.data);
  CycloneParticipantInfo p;
  p.gid.assign(msg.gid.data, msg.gid.data + n);
  for (uint32_t k = 0; k < msg.node_entities_info_seq._length; ++k) {
    const auto& node = msg.node_entities_info_seq._buffer[k];
    CycloneNodeInfo out{node.node_namespace, node.node_name, {}, {}};
    for (uint32_t r = 0; r < node.reader_gid_seq._length; ++r) {
      const auto& g = node.reader_gid_seq._buffer[r].data;
      out.readers.emplace_back(g, g + n);
    }
    for (uint32_t w = 0; w < node.writer_gid_seq._length; ++w) {
      const auto& g = node.writer_gid_seq._buffer[w].data;
      out.writers.emplace_back(g, g + n);
    }
    p.nodes.push_back(std::move(out));
  }
  return p;
}

}  // namespace

void CyclonePeer::announce_nodes(
    const std::vector<std::pair<std::string, std::string>>& ns_and_names) {
  const dds_entity_t writer = impl_->discovery_info_endpoint(true);
  dds_guid_t guid;
  dds_get_guid(impl_->participant, &guid);
  std::vector<rmw_dds_common_msg_NodeEntitiesInfo> nodes(ns_and_names.size());
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    std::memset(&nodes[i], 0, sizeof(nodes[i]));
    std::snprintf(nodes[i].node_namespace, sizeof(nodes[i].node_namespace), "%s",
                  ns_and_names[i].first.c_str());
    std::snprintf(nodes[i].node_name, sizeof(nodes[i].node_name), "%s",
                  ns_and_names[i].second.c_str());
  }
  rmw_dds_common_msg_ParticipantEntitiesInfo msg;
  std::memset(&msg, 0, sizeof(msg));
  std::memcpy(msg.gid.data, guid.v, 16);
  msg.node_entities_info_seq._length = static_cast<uint32_t>(nodes.size());
  msg.node_entities_info_seq._maximum = static_cast<uint32_t>(nodes.size());
  msg.node_entities_info_seq._buffer = nodes.data();
  msg.node_entities_info_seq._release = false;
  if (dds_write(writer, &msg) < 0) throw std::runtime_error("cyclone peer: write failed");
}

void CyclonePeer::join_ros_graph(const std::string& node) {
  announce_nodes({{"/", node}});
  impl_->discovery_info_endpoint(false);
}

std::vector<CycloneParticipantInfo> CyclonePeer::read_discovery_info(
    std::chrono::milliseconds timeout, bool humble, const std::vector<uint8_t>& until_gid) {
  const std::string ros_type = humble ? "rmw_dds_common_humble/msg/ParticipantEntitiesInfo"
                                      : "rmw_dds_common/msg/ParticipantEntitiesInfo";
  const dds_entity_t topic = impl_->topic(
      ros_type, "rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_", "ros_discovery_info");
  dds_qos_t* q = Impl::qos(DDS_DURABILITY_TRANSIENT_LOCAL, DDS_HISTORY_KEEP_ALL, 0);
  const dds_entity_t reader = dds_create_reader(impl_->participant, topic, q, nullptr);
  dds_delete_qos(q);
  if (reader < 0) throw std::runtime_error("cyclone peer: cannot read ros_discovery_info");

  std::map<std::string, CycloneParticipantInfo> latest;  // key: gid bytes
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    void* samples[8] = {};
    dds_sample_info_t infos[8];
    const dds_return_t n = dds_take(reader, samples, infos, 8, 8);
    for (dds_return_t i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      CycloneParticipantInfo p =
          humble
              ? decode(*static_cast<const rmw_dds_common_humble_msg_ParticipantEntitiesInfo*>(
                    samples[i]))
              : decode(*static_cast<const rmw_dds_common_msg_ParticipantEntitiesInfo*>(samples[i]));
      latest[std::string(p.gid.begin(), p.gid.end())] = std::move(p);
    }
    if (n > 0) dds_return_loan(reader, samples, n);
    if (!until_gid.empty()) {
      auto it = latest.find(std::string(until_gid.begin(), until_gid.end()));
      if (it != latest.end() && !it->second.nodes.empty()) break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  dds_delete(reader);
  std::vector<CycloneParticipantInfo> out;
  for (auto& [gid, p] : latest) out.push_back(std::move(p));
  return out;
}

std::vector<std::string> CyclonePeer::endpoint_user_data(const std::string& topic, bool writers,
                                                         std::size_t want,
                                                         std::chrono::milliseconds timeout) {
  const dds_entity_t reader = dds_create_reader(
      impl_->participant,
      writers ? DDS_BUILTIN_TOPIC_DCPSPUBLICATION : DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION, nullptr,
      nullptr);
  if (reader < 0) throw std::runtime_error("cyclone peer: cannot read the builtin endpoint topic");
  std::map<std::string, std::string> seen;  // key: endpoint GUID
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (seen.size() < want && std::chrono::steady_clock::now() < deadline) {
    void* samples[8] = {};
    dds_sample_info_t infos[8];
    const dds_return_t n = dds_take(reader, samples, infos, 8, 8);
    for (dds_return_t i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      const auto* e = static_cast<const dds_builtintopic_endpoint_t*>(samples[i]);
      if (!e->topic_name || topic != e->topic_name) continue;
      void* value = nullptr;
      size_t size = 0;
      std::string data;
      if (e->qos && dds_qget_userdata(e->qos, &value, &size) && value) {
        data.assign(static_cast<const char*>(value), size);
        dds_free(value);
      }
      seen[std::string(reinterpret_cast<const char*>(e->key.v), sizeof(e->key.v))] = data;
    }
    if (n > 0) dds_return_loan(reader, samples, n);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  dds_delete(reader);
  std::vector<std::string> out;
  for (auto& [guid, data] : seen) out.push_back(std::move(data));
  return out;
}

}  // namespace iahrl::testing
