// ROS 2 graph presence: an independent Cyclone DDS reader decodes ros_discovery_info and finds
// every component as a node with its GIDs; USER_DATA carries the enclave; Humble's layout.

#include <chrono>
#include <map>
#include <set>
#include <thread>

#include <gtest/gtest.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>

#include "cyclone_peer.hpp"
#include "iahrl/graph/loader.hpp"
#include "iahrl/graph/naming.hpp"
#include "iahrl/graph/probe.hpp"
#include "iahrl/graph/ros_graph.hpp"
#include "iahrl/idl/type_info.hpp"
#include "rcl_interfaces/msg/log.hpp"
#include "iahrl/testing/harness.hpp"
#include "iahrl/testing/isolation.hpp"

namespace {

using namespace std::chrono_literals;
namespace dds = eprosima::fastdds::dds;
using iahrl::graph::Guid;

// GID bytes as a string (a map key; GCC 12 warns wrongly on maps keyed by byte vectors).
std::string key(const std::vector<uint8_t>& v) { return std::string(v.begin(), v.end()); }
std::string bytes(const Guid& g) {
  return key(iahrl::graph::gid_bytes(g, iahrl::graph::RosDistro::kJazzy));
}

class RosPresence : public iahrl::testing::ComponentHarness {};

TEST_F(RosPresence, CycloneFindsEveryComponentAsANodeWithItsGids) {
  load("demo::Talker", "talker", "{rate_hz: 5.0}");
  load("demo::Listener", "listener", "{}", "/robot");
  iahrl::testing::CyclonePeer cyclone(iahrl::testing::test_domain());
  const std::string own = bytes(container().participant()->guid());
  const auto participants =
      cyclone.read_discovery_info(20s, false, std::vector<uint8_t>(own.begin(), own.end()));
  const iahrl::testing::CycloneParticipantInfo* ours = nullptr;
  for (const auto& p : participants) {
    if (key(p.gid) == own) ours = &p;
  }
  ASSERT_NE(ours, nullptr) << "no ros_discovery_info from the container's participant";
  std::map<std::string, const iahrl::testing::CycloneNodeInfo*> nodes;
  for (const auto& n : ours->nodes) nodes[n.ns + (n.ns == "/" ? "" : "/") + n.name] = &n;
  ASSERT_TRUE(nodes.count("/talker"));
  ASSERT_TRUE(nodes.count("/robot/listener"));
  // Two topics each, and the six parameter services' reply writers and request readers.
  EXPECT_EQ(nodes["/talker"]->writers.size(), 2u + 6u);
  EXPECT_EQ(nodes["/talker"]->readers.size(), 6u);
  EXPECT_EQ(nodes["/robot/listener"]->readers.size(), 2u + 6u);

  // The GIDs are the DataWriter/DataReader GUIDs that DDS discovery reports for those topics.
  iahrl::graph::GraphProbe probe(iahrl::testing::test_domain(), true,
                                 iahrl::graph::RosDistro::kJazzy);
  std::map<std::string, std::string> topic_of;
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while (topic_of.size() < 4 + 24 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(50ms);
    topic_of.clear();
    for (const auto& e : probe.endpoints()) topic_of[bytes(e.guid)] = e.dds_topic;
  }
  std::set<std::string> talker_topics, listener_topics;
  for (const auto& g : nodes["/talker"]->writers) talker_topics.insert(topic_of[key(g)]);
  for (const auto& g : nodes["/robot/listener"]->readers) {
    listener_topics.insert(topic_of[key(g)]);
  }
  const char* services[] = {"list_parameters", "describe_parameters",
                            "get_parameters",  "get_parameter_types",
                            "set_parameters",  "set_parameters_atomically"};
  std::set<std::string> talker_expected{"rt/chatter", "rt/ping"};
  std::set<std::string> listener_expected{"rt/robot/chatter", "rt/robot/ping"};
  for (const char* s : services) {
    talker_expected.insert(std::string("rr/talker/") + s + "Reply");
    listener_expected.insert(std::string("rq/robot/listener/") + s + "Request");
  }
  EXPECT_EQ(talker_topics, talker_expected);
  EXPECT_EQ(listener_topics, listener_expected);
}

TEST_F(RosPresence, ParticipantUserDataCarriesTheEnclave) {
  struct Listener : dds::DomainParticipantListener {
    std::mutex m;
    std::map<std::string, std::string> user_data;
    void on_participant_discovery(
        dds::DomainParticipant*,
        eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
      std::lock_guard lock(m);
      const auto& d = info.info.m_userData;
      user_data[bytes(Guid(info.info.m_guid.guidPrefix,
                           eprosima::fastrtps::rtps::c_EntityId_RTPSParticipant))] =
          std::string(d.begin(), d.end());
    }
  } listener;
  auto* p = dds::DomainParticipantFactory::get_instance()->create_participant(
      iahrl::testing::test_domain(), iahrl::testing::loopback_participant_qos("probe"), &listener);
  ASSERT_NE(p, nullptr);
  const auto own = bytes(container().participant()->guid());
  std::string data;
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while (data.empty() && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(20ms);
    std::lock_guard lock(listener.m);
    if (listener.user_data.count(own)) data = listener.user_data[own];
  }
  p->set_listener(nullptr);
  dds::DomainParticipantFactory::get_instance()->delete_participant(p);
  EXPECT_EQ(data, std::string("enclave=/;\0", 11));
}

// Every endpoint announces its type's RIHS01 hash as Jazzy's rmw_fastrtps does, read by an
// independent Cyclone DDS participant from discovery: std_msgs/msg/String's is Jazzy's value.
TEST_F(RosPresence, EveryEndpointAnnouncesItsTypeHash) {
  load("demo::Talker", "talker", "{rate_hz: 5.0}");
  load("demo::Listener", "listener", "{}");
  iahrl::testing::CyclonePeer cyclone(iahrl::testing::test_domain());
  const std::string want =
      "typehash=RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18;";
  const auto writers = cyclone.endpoint_user_data("rt/chatter", true, 1, 20s);
  ASSERT_EQ(writers.size(), 1u);
  EXPECT_EQ(writers[0], want) << "no NUL, as rmw_dds_common encodes it";
  const auto readers = cyclone.endpoint_user_data("rt/chatter", false, 1, 20s);
  ASSERT_EQ(readers.size(), 1u);
  EXPECT_EQ(readers[0], want);
  const auto discovery = cyclone.endpoint_user_data("ros_discovery_info", true, 1, 20s);
  ASSERT_GE(discovery.size(), 1u);
  EXPECT_EQ(iahrl::graph::type_hash_from_user_data(
                std::vector<uint8_t>(discovery[0].begin(), discovery[0].end())),
            iahrl::idl::find_type("rmw_dds_common/msg/ParticipantEntitiesInfo")->type_hash);
}

// Log lines on /rosout as rclcpp publishes them: rcl_interfaces/msg/Log with the node's logger
// name, the level, and the call site; transient local, so a late reader gets earlier lines.
TEST_F(RosPresence, LogLinesArePublishedOnRosout) {
  load("demo::Talker", "talker", "{rate_hz: 20.0}", "/robot");
  std::this_thread::sleep_for(300ms);  // some lines before the reader exists
  iahrl::graph::SubscriptionOptions<rcl_interfaces::msg::Log> opts;
  opts.qos = iahrl::graph::Qos::ros_default().keep_last(1000);
  opts.qos.durability = iahrl::graph::Qos::Durability::kTransientLocal;
  opts.copy = true;
  auto& lines = inbox<rcl_interfaces::msg::Log>("/rosout", opts);
  ASSERT_TRUE(lines.wait(3)) << "no log line on /rosout";
  const rcl_interfaces::msg::Log l = lines.samples()[0];
  EXPECT_EQ(l.name(), "robot.talker");
  EXPECT_EQ(l.level(), 20) << "INFO";
  EXPECT_EQ(l.msg().rfind("published ", 0), 0u) << l.msg();
  EXPECT_NE(l.file().find("components/demo/"), std::string::npos) << l.file();
  EXPECT_NE(l.function().find("Talker"), std::string::npos) << l.function();
  EXPECT_GT(l.line(), 0u);
  const int64_t now_s = std::chrono::duration_cast<std::chrono::seconds>(
                            std::chrono::system_clock::now().time_since_epoch())
                            .count();
  EXPECT_NEAR(static_cast<double>(l.stamp().sec()), static_cast<double>(now_s), 10.0)
      << "stamped with the wall clock";
}

TEST(RosGraphUserData, TypeHashEntriesParse) {
  using iahrl::graph::type_hash_from_user_data;
  auto bytes_of = [](const std::string& s) { return std::vector<uint8_t>(s.begin(), s.end()); };
  EXPECT_EQ(type_hash_from_user_data(bytes_of("typehash=RIHS01_ab;")), "RIHS01_ab");
  EXPECT_EQ(type_hash_from_user_data(bytes_of("enclave=/;typehash=RIHS01_cd;")), "RIHS01_cd");
  EXPECT_EQ(type_hash_from_user_data(bytes_of(std::string("typehash=RIHS01_ef\0", 19))),
            "RIHS01_ef");
  EXPECT_EQ(type_hash_from_user_data(bytes_of("enclave=/;")), "");
  EXPECT_EQ(type_hash_from_user_data({}), "");
  EXPECT_TRUE(iahrl::graph::type_hash_user_data("").empty()) << "no hash, no USER_DATA";
}

TEST(RosPresenceForeign, NodesOfOtherRos2ParticipantsAreListed) {
  // A Cyclone participant announcing a node as rmw_cyclonedds does: our probe (the base of
  // `iahrl node list`) lists it beside nothing of ours.
  iahrl::testing::CyclonePeer cyclone(iahrl::testing::test_domain());
  cyclone.announce_nodes({{"/", "rclpy_listener"}, {"/tools", "bag_player"}});
  iahrl::graph::GraphProbe probe(iahrl::testing::test_domain(), true,
                                 iahrl::graph::RosDistro::kJazzy);
  std::set<std::string> names;
  const auto deadline = std::chrono::steady_clock::now() + 20s;
  while (names.size() < 2 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(50ms);
    names.clear();
    for (const auto& p : probe.nodes()) {
      for (const auto& n : p.nodes) names.insert(iahrl::graph::node_fqn(n.ns, n.name));
    }
  }
  EXPECT_EQ(names, (std::set<std::string>{"/rclpy_listener", "/tools/bag_player"}));
}

TEST(RosPresenceHumble, AnnouncesTwentyFourByteGids) {
  iahrl::graph::ContainerOptions o;
  o.name = "humble";
  o.domain_id = iahrl::testing::test_domain();
  o.localhost_only = true;
  o.distro = iahrl::graph::RosDistro::kHumble;
  iahrl::graph::Container c(o, iahrl::graph::PluginIndex::load_default());
  iahrl::graph::ComponentSpec spec;
  spec.plugin = "demo::Echo";
  spec.name = "relay";
  c.add(spec);
  iahrl::testing::CyclonePeer cyclone(o.domain_id);
  const auto own =
      iahrl::graph::gid_bytes(c.participant()->guid(), iahrl::graph::RosDistro::kHumble);
  const auto seen = cyclone.read_discovery_info(20s, /*humble=*/true, own);
  ASSERT_EQ(seen.size(), 1u);
  ASSERT_EQ(seen[0].gid.size(), 24u);
  EXPECT_EQ(key(seen[0].gid), key(own));
  EXPECT_EQ(std::vector<uint8_t>(seen[0].gid.begin() + 16, seen[0].gid.end()),
            std::vector<uint8_t>(8, 0));
  bool relay = false;
  for (const auto& n : seen[0].nodes) {
    // one subscription and the six parameter services' request readers
    relay |= n.name == "relay" && n.readers.size() == 1 + 6 && n.readers[0].size() == 24;
  }
  EXPECT_TRUE(relay);
}

}  // namespace
