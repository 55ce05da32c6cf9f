// The ROS 2 parameter services of a component, called by a plain Fast DDS client that speaks
// rmw_fastrtps's request/reply format (its own participant, the rq/ and rr/ topics, the reply
// paired with the request by related_sample_identity), and /parameter_events.

#include <chrono>
#include <optional>
#include <thread>

#include <gtest/gtest.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/common/WriteParams.h>

#include "iahrl/graph/param_server.hpp"
#include "iahrl/testing/harness.hpp"
#include "iahrl/testing/isolation.hpp"
#include "rcl_interfaces/msg/log.hpp"
#include "rcl_interfaces/msg/parameter_event.hpp"
#include "rcl_interfaces/srv/describe_parameters.hpp"
#include "rcl_interfaces/srv/get_parameter_types.hpp"
#include "rcl_interfaces/srv/get_parameters.hpp"
#include "rcl_interfaces/srv/list_parameters.hpp"
#include "rcl_interfaces/srv/set_parameters.hpp"
#include "rcl_interfaces/srv/set_parameters_atomically.hpp"
#include "std_msgs/msg/string.hpp"

namespace {

using namespace std::chrono_literals;
namespace dds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;
namespace ri = rcl_interfaces;

constexpr uint8_t kNotSet = 0, kInteger = 2, kDouble = 3, kString = 4;

// A service client on its own participant, as rmw_fastrtps's: the request's
// related_sample_identity names the client's reply reader, and a reply is the client's when its
// related_sample_identity is (that reader, the request's sequence number).
class RmwClient {
 public:
  explicit RmwClient(uint32_t domain) {
    participant_ = dds::DomainParticipantFactory::get_instance()->create_participant(
        domain, iahrl::testing::loopback_participant_qos("param_client"));
    publisher_ = participant_->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
    subscriber_ = participant_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  }
  ~RmwClient() {
    participant_->delete_contained_entities();
    dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }

  template <class Req, class Resp>
  std::optional<Resp> call(const std::string& service, const Req& request,
                           rtps::SampleIdentity* reply_identity = nullptr) {
    Endpoints& e = endpoints<Req, Resp>(service);
    rtps::WriteParams params;
    params.related_sample_identity().writer_guid(e.reader->guid());
    if (!e.writer->write(const_cast<Req*>(&request), params)) return std::nullopt;
    const rtps::SequenceNumber_t seq = params.sample_identity().sequence_number();
    const auto deadline = std::chrono::steady_clock::now() + 10s;
    while (std::chrono::steady_clock::now() < deadline) {
      Resp resp;
      dds::SampleInfo info;
      if (e.reader->take_next_sample(&resp, &info) == ReturnCode_t::RETCODE_OK) {
        if (info.valid_data && info.related_sample_identity.writer_guid() == e.reader->guid() &&
            info.related_sample_identity.sequence_number() == seq) {
          if (reply_identity) *reply_identity = info.related_sample_identity;
          return resp;
        }
        continue;
      }
      std::this_thread::sleep_for(2ms);
    }
    return std::nullopt;
  }

  dds::DataReader* reply_reader(const std::string& service) {
    return by_service_.at(service).reader;
  }

 private:
  struct Endpoints {
    dds::DataWriter* writer = nullptr;
    dds::DataReader* reader = nullptr;
  };

  template <class Req, class Resp>
  Endpoints& endpoints(const std::string& service) {
    if (auto it = by_service_.find(service); it != by_service_.end()) return it->second;
    const auto& rq_type = iahrl::idl::MsgTraits<Req>::info();
    const auto& rr_type = iahrl::idl::MsgTraits<Resp>::info();
    dds::TypeSupport(rq_type.make_type()).register_type(participant_);
    dds::TypeSupport(rr_type.make_type()).register_type(participant_);
    dds::Topic* rq = participant_->create_topic("rq" + service + "Request", rq_type.dds_name,
                                                dds::TOPIC_QOS_DEFAULT);
    dds::Topic* rr = participant_->create_topic("rr" + service + "Reply", rr_type.dds_name,
                                                dds::TOPIC_QOS_DEFAULT);
    dds::DataWriterQos wq = dds::DATAWRITER_QOS_DEFAULT;
    wq.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
    wq.durability().kind = dds::VOLATILE_DURABILITY_QOS;
    dds::DataReaderQos rq_qos = dds::DATAREADER_QOS_DEFAULT;
    rq_qos.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
    rq_qos.durability().kind = dds::VOLATILE_DURABILITY_QOS;
    rq_qos.history().kind = dds::KEEP_ALL_HISTORY_QOS;
    Endpoints e;
    e.reader = subscriber_->create_datareader(rr, rq_qos);
    e.writer = publisher_->create_datawriter(rq, wq);
    // As rclpy's wait_for_service: the server's request reader and reply writer are matched.
    const auto deadline = std::chrono::steady_clock::now() + 10s;
    while (std::chrono::steady_clock::now() < deadline) {
      dds::PublicationMatchedStatus pm;
      dds::SubscriptionMatchedStatus sm;
      e.writer->get_publication_matched_status(pm);
      e.reader->get_subscription_matched_status(sm);
      if (pm.current_count > 0 && sm.current_count > 0) break;
      std::this_thread::sleep_for(5ms);
    }
    return by_service_[service] = e;
  }

  dds::DomainParticipant* participant_ = nullptr;
  dds::Publisher* publisher_ = nullptr;
  dds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, Endpoints> by_service_;
};

ri::msg::Parameter parameter(const std::string& name, const std::string& value) {
  ri::msg::Parameter p;
  p.name(name);
  p.value().type(kString);
  p.value().string_value(value);
  return p;
}

ri::msg::Parameter parameter(const std::string& name, double value) {
  ri::msg::Parameter p;
  p.name(name);
  p.value().type(kDouble);
  p.value().double_value(value);
  return p;
}

class ParamServices : public iahrl::testing::ComponentHarness {
 protected:
  ri::msg::ParameterValue get(RmwClient& client, const std::string& node, const std::string& name) {
    ri::srv::GetParameters_Request q;
    q.names({name});
    auto r = client.call<ri::srv::GetParameters_Request, ri::srv::GetParameters_Response>(
        node + "/get_parameters", q);
    EXPECT_TRUE(r.has_value());
    if (!r || r->values().size() != 1) return {};
    return r->values()[0];
  }
};

TEST_F(ParamServices, ListGetTypesAndDescribeEveryDeclaredParameter) {
  load("demo::Talker", "talker", "{rate_hz: 5.0}", "/robot");
  RmwClient client(iahrl::testing::test_domain());

  rtps::SampleIdentity replied;
  ri::srv::ListParameters_Request list;
  auto names = client.call<ri::srv::ListParameters_Request, ri::srv::ListParameters_Response>(
      "/robot/talker/list_parameters", list, &replied);
  ASSERT_TRUE(names.has_value()) << "no reply on rr/robot/talker/list_parametersReply";
  EXPECT_EQ(
      names->result().names(),
      (std::vector<std::string>{"count", "log_level", "ping_reliability", "rate_hz", "text"}));
  EXPECT_TRUE(names->result().prefixes().empty());
  // The reply names the client's reply reader, as rmw_fastrtps's server does.
  EXPECT_EQ(replied.writer_guid(), client.reply_reader("/robot/talker/list_parameters")->guid());

  const ri::msg::ParameterValue rate = get(client, "/robot/talker", "rate_hz");
  EXPECT_EQ(rate.type(), kDouble);
  EXPECT_EQ(rate.double_value(), 5.0);
  const ri::msg::ParameterValue count = get(client, "/robot/talker", "count");
  EXPECT_EQ(count.type(), kInteger);
  EXPECT_EQ(count.integer_value(), 0) << "a default that was not set is reported too";
  EXPECT_EQ(get(client, "/robot/talker", "no_such").type(), kNotSet);

  ri::srv::GetParameterTypes_Request types;
  types.names({"text", "count", "no_such"});
  auto t = client.call<ri::srv::GetParameterTypes_Request, ri::srv::GetParameterTypes_Response>(
      "/robot/talker/get_parameter_types", types);
  ASSERT_TRUE(t.has_value());
  EXPECT_EQ(t->types(), (std::vector<uint8_t>{kString, kInteger, kNotSet}));

  ri::srv::DescribeParameters_Request describe;
  describe.names({"text", "rate_hz"});
  auto d = client.call<ri::srv::DescribeParameters_Request, ri::srv::DescribeParameters_Response>(
      "/robot/talker/describe_parameters", describe);
  ASSERT_TRUE(d.has_value());
  ASSERT_EQ(d->descriptors().size(), 2u);
  EXPECT_EQ(d->descriptors()[0].name(), "text");
  EXPECT_FALSE(d->descriptors()[0].read_only());
  EXPECT_EQ(d->descriptors()[1].type(), kDouble);
  EXPECT_TRUE(d->descriptors()[1].read_only());
  EXPECT_NE(d->descriptors()[1].additional_constraints().find("read-only"), std::string::npos);
}

TEST_F(ParamServices, ALiveParameterIsAppliedAndAnnouncedAReadOnlyOneIsRefused) {
  auto& events = inbox<ri::msg::ParameterEvent>("/parameter_events");
  auto& chatter = inbox<std_msgs::msg::String>("/chatter");
  load("demo::Talker", "talker", "{rate_hz: 50.0}");
  ASSERT_TRUE(events.wait(1, 10s)) << "no ParameterEvent when the component declared its own";
  EXPECT_EQ(events.samples()[0].node(), "/talker");
  EXPECT_EQ(events.samples()[0].new_parameters().size(), 5u) << "4 of the talker's, log_level";

  RmwClient client(iahrl::testing::test_domain());
  using SetReq = ri::srv::SetParameters_Request;
  using SetResp = ri::srv::SetParameters_Response;
  SetReq set;
  set.parameters({parameter("text", std::string("hi")), parameter("rate_hz", 1.0),
                  parameter("text_typo", std::string("x")), parameter("text", 3.0)});
  auto r = client.call<SetReq, SetResp>("/talker/set_parameters", set);
  ASSERT_TRUE(r.has_value());
  ASSERT_EQ(r->results().size(), 4u);
  EXPECT_TRUE(r->results()[0].successful()) << r->results()[0].reason();
  EXPECT_FALSE(r->results()[1].successful());
  EXPECT_NE(r->results()[1].reason().find("read-only"), std::string::npos)
      << r->results()[1].reason();
  EXPECT_NE(r->results()[2].reason().find("not declared"), std::string::npos);
  EXPECT_NE(r->results()[3].reason().find("of type string"), std::string::npos)
      << r->results()[3].reason();
  EXPECT_EQ(get(client, "/talker", "text").string_value(), "hi");
  EXPECT_EQ(get(client, "/talker", "rate_hz").double_value(), 50.0);

  // The component refuses a value: the value in effect stays.
  set.parameters({parameter("text", std::string(""))});
  r = client.call<SetReq, SetResp>("/talker/set_parameters", set);
  ASSERT_TRUE(r.has_value());
  EXPECT_FALSE(r->results()[0].successful());
  EXPECT_NE(r->results()[0].reason().find("must not be empty"), std::string::npos);
  EXPECT_EQ(get(client, "/talker", "text").string_value(), "hi");

  // The change is announced and the component acts on it.
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  bool announced = false, used = false;
  while (std::chrono::steady_clock::now() < deadline && !(announced && used)) {
    for (const auto& e : events.samples()) {
      for (const auto& p : e.changed_parameters()) {
        announced |= p.name() == "text" && p.value().string_value() == "hi";
      }
    }
    for (const auto& s : chatter.samples()) used |= s.data().rfind("hi: ", 0) == 0;
    std::this_thread::sleep_for(20ms);
  }
  EXPECT_TRUE(announced) << "no changed_parameters event for text";
  EXPECT_TRUE(used) << "the talker did not publish with the new text";

  // Atomically: one value refused, none applied.
  using AtomReq = ri::srv::SetParametersAtomically_Request;
  using AtomResp = ri::srv::SetParametersAtomically_Response;
  AtomReq atom;
  atom.parameters({parameter("text", std::string("both")), parameter("rate_hz", 2.0)});
  auto a = client.call<AtomReq, AtomResp>("/talker/set_parameters_atomically", atom);
  ASSERT_TRUE(a.has_value());
  EXPECT_FALSE(a->result().successful());
  EXPECT_EQ(get(client, "/talker", "text").string_value(), "hi");
  atom.parameters({parameter("text", std::string("both"))});
  a = client.call<AtomReq, AtomResp>("/talker/set_parameters_atomically", atom);
  ASSERT_TRUE(a.has_value());
  EXPECT_TRUE(a->result().successful()) << a->result().reason();
  EXPECT_EQ(get(client, "/talker", "text").string_value(), "both");
}

// Every component's log_level is live: its threshold for stderr and /rosout.
TEST_F(ParamServices, LogLevelIsLiveForEveryComponent) {
  iahrl::graph::SubscriptionOptions<rcl_interfaces::msg::Log> opts;
  opts.qos = iahrl::graph::Qos::ros_default().keep_last(1000);
  opts.copy = true;
  auto& lines = inbox<rcl_interfaces::msg::Log>("/rosout", opts);
  load("demo::Talker", "talker", "{rate_hz: 50.0}");
  ASSERT_TRUE(lines.wait(3)) << "no info line on /rosout at the default level";

  RmwClient client(iahrl::testing::test_domain());
  EXPECT_EQ(get(client, "/talker", "log_level").string_value(), "info");
  using SetReq = ri::srv::SetParameters_Request;
  using SetResp = ri::srv::SetParameters_Response;
  SetReq set;
  set.parameters({parameter("log_level", std::string("loud"))});
  auto r = client.call<SetReq, SetResp>("/talker/set_parameters", set);
  ASSERT_TRUE(r.has_value());
  EXPECT_FALSE(r->results()[0].successful());
  EXPECT_NE(r->results()[0].reason().find("debug, info, warn or error"), std::string::npos)
      << r->results()[0].reason();

  set.parameters({parameter("log_level", std::string("warn"))});
  r = client.call<SetReq, SetResp>("/talker/set_parameters", set);
  ASSERT_TRUE(r.has_value());
  EXPECT_TRUE(r->results()[0].successful()) << r->results()[0].reason();
  std::this_thread::sleep_for(100ms);  // lines logged before the set may still be on the way
  const std::size_t before = lines.size();
  std::this_thread::sleep_for(400ms);  // 20 info lines at 50 Hz, were they not filtered
  EXPECT_EQ(lines.size(), before) << "info lines after log_level: warn";

  set.parameters({parameter("log_level", std::string("info"))});
  ASSERT_TRUE((client.call<SetReq, SetResp>("/talker/set_parameters", set)));
  EXPECT_TRUE(lines.wait(before + 3)) << "no info lines after log_level: info again";
}

TEST_F(ParamServices, TheServerAnswersNoOtherClientsRequest) {
  load("demo::Talker", "talker", "{rate_hz: 5.0}");
  RmwClient one(iahrl::testing::test_domain()), two(iahrl::testing::test_domain());
  ri::srv::ListParameters_Request list;
  using Resp = ri::srv::ListParameters_Response;
  ASSERT_TRUE((one.call<ri::srv::ListParameters_Request, Resp>("/talker/list_parameters", list)));
  ASSERT_TRUE((two.call<ri::srv::ListParameters_Request, Resp>("/talker/list_parameters", list)));
  // Both replies reach both readers (one topic); each names the reader it is for.
  std::this_thread::sleep_for(200ms);
  for (RmwClient* c : {&one, &two}) {
    dds::DataReader* r = c->reply_reader("/talker/list_parameters");
    Resp resp;
    dds::SampleInfo info;
    while (r->take_next_sample(&resp, &info) == ReturnCode_t::RETCODE_OK) {
      EXPECT_NE(info.related_sample_identity.writer_guid(), r->guid())
          << "a second reply for a request already answered";
    }
  }
}

TEST(ParamListing, PrefixesAndDepthAsRclcpp) {
  using iahrl::graph::list_parameters;
  const std::vector<std::string> names{"a", "b.c", "b.d.e", "bx"};
  auto all = list_parameters(names, {}, 0);
  EXPECT_EQ(all.names, names);
  EXPECT_EQ(all.prefixes, (std::vector<std::string>{"b", "b.d"}));
  EXPECT_EQ(list_parameters(names, {}, 1).names, (std::vector<std::string>{"a", "bx"}));
  EXPECT_EQ(list_parameters(names, {"b"}, 0).names, (std::vector<std::string>{"b.c", "b.d.e"}));
  // rclcpp counts the dot after the prefix too: depth 1 lists nothing below "b", depth 2 "b.c".
  EXPECT_TRUE(list_parameters(names, {"b"}, 1).names.empty());
  EXPECT_EQ(list_parameters(names, {"b"}, 2).names, (std::vector<std::string>{"b.c"}));
  EXPECT_EQ(list_parameters(names, {"bx"}, 0).names, (std::vector<std::string>{"bx"}));
}

TEST(ParamValues, RoundTripThroughTheRosMessage) {
  using iahrl::graph::ParamValue;
  for (const ParamValue& v :
       {ParamValue(true), ParamValue(int64_t{-3}), ParamValue(2.5), ParamValue(std::string("x")),
        ParamValue(std::vector<int64_t>{1, 2}), ParamValue(std::vector<double>{0.5}),
        ParamValue(std::vector<std::string>{"p", "q"})}) {
    const auto back = iahrl::graph::from_ros(iahrl::graph::to_ros(v));
    ASSERT_TRUE(back.has_value());
    EXPECT_EQ(*back, v);
  }
  EXPECT_FALSE(iahrl::graph::from_ros(ri::msg::ParameterValue{}).has_value());
}

}  // namespace
