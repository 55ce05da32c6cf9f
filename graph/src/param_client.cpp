#include "iahrl/graph/param_client.hpp"

#include <map>
#include <sstream>
#include <thread>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/common/WriteParams.h>
#include <yaml-cpp/yaml.h>

#include "iahrl/graph/errors.hpp"
#include "iahrl/graph/param_server.hpp"
#include "iahrl/graph/ros_graph.hpp"
#include "iahrl/graph/security.hpp"
#include "iahrl/graph/transport.hpp"
#include "rcl_interfaces/srv/describe_parameters.hpp"
#include "rcl_interfaces/srv/get_parameters.hpp"
#include "rcl_interfaces/srv/list_parameters.hpp"
#include "rcl_interfaces/srv/set_parameters.hpp"

namespace iahrl::graph {

namespace dds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;
namespace ri = rcl_interfaces;

struct ParameterClient::Impl {
  dds::DomainParticipant* participant = nullptr;
  dds::Publisher* publisher = nullptr;
  dds::Subscriber* subscriber = nullptr;
  std::string node;
  std::chrono::milliseconds timeout;
  struct Endpoints {
    dds::DataWriter* writer = nullptr;
    dds::DataReader* reader = nullptr;
  };
  std::map<std::string, Endpoints> services;

  template <class Req, class Resp>
  Endpoints& endpoints(const std::string& service) {
    if (auto it = services.find(service); it != services.end()) return it->second;
    const idl::TypeInfo& rq_type = idl::MsgTraits<Req>::info();
    const idl::TypeInfo& rr_type = idl::MsgTraits<Resp>::info();
    dds::TypeSupport(rq_type.make_type()).register_type(participant);
    dds::TypeSupport(rr_type.make_type()).register_type(participant);
    const std::string path = (node == "/" ? "" : node) + "/" + service;
    dds::Topic* rq = participant->create_topic("rq" + path + "Request", rq_type.dds_name,
                                               dds::TOPIC_QOS_DEFAULT);
    dds::Topic* rr =
        participant->create_topic("rr" + path + "Reply", rr_type.dds_name, dds::TOPIC_QOS_DEFAULT);
    if (!rq || !rr) throw GraphError("cannot create the topics of " + path);
    // rmw_qos_profile_services_default: reliable, volatile, keep last 10.
    dds::DataWriterQos wq = dds::DATAWRITER_QOS_DEFAULT;
    wq.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
    wq.durability().kind = dds::VOLATILE_DURABILITY_QOS;
    wq.history().depth = 10;
    wq.user_data().data_vec(type_hash_user_data(rq_type.type_hash));
    dds::DataReaderQos rq_qos = dds::DATAREADER_QOS_DEFAULT;
    rq_qos.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
    rq_qos.durability().kind = dds::VOLATILE_DURABILITY_QOS;
    rq_qos.history().depth = 10;
    rq_qos.user_data().data_vec(type_hash_user_data(rr_type.type_hash));
    Endpoints e;
    e.reader = subscriber->create_datareader(rr, rq_qos);
    e.writer = publisher->create_datawriter(rq, wq);
    if (!e.reader || !e.writer) throw GraphError("cannot create the endpoints of " + path);
    // As rclpy's wait_for_service: the server's request reader and reply writer are matched.
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      dds::PublicationMatchedStatus pm;
      dds::SubscriptionMatchedStatus sm;
      e.writer->get_publication_matched_status(pm);
      e.reader->get_subscription_matched_status(sm);
      if (pm.current_count > 0 && sm.current_count > 0) break;
      if (std::chrono::steady_clock::now() > deadline) {
        throw GraphError("no " + path + " service on the domain (is " + node + " running?)");
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return services[service] = e;
  }

  template <class Req, class Resp>
  Resp call(const std::string& service, const Req& request) {
    Endpoints& e = endpoints<Req, Resp>(service);
    rtps::WriteParams params;
    params.related_sample_identity().writer_guid(e.reader->guid());
    if (!e.writer->write(const_cast<Req*>(&request), params)) {
      throw GraphError("cannot send a request to " + node + "/" + service);
    }
    const rtps::SequenceNumber_t seq = params.sample_identity().sequence_number();
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      Resp resp;
      dds::SampleInfo info;
      if (e.reader->take_next_sample(&resp, &info) == ReturnCode_t::RETCODE_OK) {
        if (info.valid_data && info.related_sample_identity.writer_guid() == e.reader->guid() &&
            info.related_sample_identity.sequence_number() == seq) {
          return resp;
        }
        continue;  // another client's reply, or an earlier one
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    throw GraphError(node + "/" + service + " did not answer within " +
                     std::to_string(timeout.count()) + " ms");
  }
};

ParameterClient::ParameterClient(unsigned domain_id, bool localhost_only, std::string node,
                                 std::chrono::milliseconds timeout)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.node = std::move(node);
  m.timeout = timeout;
  dds::DomainParticipantQos q = dds::PARTICIPANT_QOS_DEFAULT;
  set_ros_participant(q, security_from_env());  // the enclave "/" or the override
  make_transports(q, discovery_for(localhost_only), domain_id, /*shared_memory=*/false);
  m.participant = dds::DomainParticipantFactory::get_instance()->create_participant(domain_id, q);
  if (!m.participant)
    throw GraphError("cannot create a participant on domain " + std::to_string(domain_id));
  m.publisher = m.participant->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
  m.subscriber = m.participant->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
}

ParameterClient::~ParameterClient() {
  impl_->participant->delete_contained_entities();
  dds::DomainParticipantFactory::get_instance()->delete_participant(impl_->participant);
}

std::vector<std::string> ParameterClient::list() {
  ri::srv::ListParameters_Request q;
  auto r = impl_->call<ri::srv::ListParameters_Request, ri::srv::ListParameters_Response>(
      "list_parameters", q);
  std::vector<std::string> names = r.result().names();
  std::sort(names.begin(), names.end());
  return names;
}

std::optional<ParamValue> ParameterClient::get(const std::string& name) {
  ri::srv::GetParameters_Request q;
  q.names({name});
  auto r = impl_->call<ri::srv::GetParameters_Request, ri::srv::GetParameters_Response>(
      "get_parameters", q);
  if (r.values().empty()) return std::nullopt;
  return from_ros(r.values()[0]);
}

std::optional<std::string> ParameterClient::set(const std::string& name, const ParamValue& value) {
  ri::srv::SetParameters_Request q;
  ri::msg::Parameter p;
  p.name(name);
  p.value(to_ros(value));
  q.parameters({p});
  auto r = impl_->call<ri::srv::SetParameters_Request, ri::srv::SetParameters_Response>(
      "set_parameters", q);
  if (r.results().empty()) return "the node answered with no result";
  if (r.results()[0].successful()) return std::nullopt;
  return r.results()[0].reason();
}

ParameterClient::Description ParameterClient::describe(const std::string& name) {
  ri::srv::DescribeParameters_Request q;
  q.names({name});
  auto r = impl_->call<ri::srv::DescribeParameters_Request, ri::srv::DescribeParameters_Response>(
      "describe_parameters", q);
  Description d;
  if (r.descriptors().empty() || r.descriptors()[0].type() == 0) return d;
  d.known = true;
  d.read_only = r.descriptors()[0].read_only();
  d.description = r.descriptors()[0].description();
  d.constraints = r.descriptors()[0].additional_constraints();
  return d;
}

namespace {

std::optional<ParamValue> scalar(const YAML::Node& n) {
  if (!n.IsScalar() || n.Tag() == "!") return std::nullopt;  // quoted: a string
  const std::string s = n.Scalar();
  if (s == "true" || s == "True") return true;
  if (s == "false" || s == "False") return false;
  char* end = nullptr;
  errno = 0;
  const long long i = std::strtoll(s.c_str(), &end, 10);
  if (!s.empty() && *end == '\0' && errno == 0) return static_cast<int64_t>(i);
  const double d = std::strtod(s.c_str(), &end);
  if (!s.empty() && *end == '\0') return d;
  return std::nullopt;
}

}  // namespace

ParamValue parse_param_value(const std::string& text) {
  YAML::Node n;
  try {
    n = YAML::Load(text);
  } catch (const YAML::Exception&) {
    return text;
  }
  if (n.IsSequence()) {
    std::vector<ParamValue> items;
    for (const auto& e : n) {
      auto v = scalar(e);
      items.push_back(v ? *v : ParamValue(e.IsScalar() ? e.Scalar() : YAML::Dump(e)));
    }
    auto all = [&](auto pred) { return std::all_of(items.begin(), items.end(), pred); };
    if (!items.empty() &&
        all([](const ParamValue& v) { return std::holds_alternative<int64_t>(v); })) {
      std::vector<int64_t> out;
      for (const auto& v : items) out.push_back(std::get<int64_t>(v));
      return out;
    }
    if (!items.empty() && all([](const ParamValue& v) {
          return std::holds_alternative<int64_t>(v) || std::holds_alternative<double>(v);
        })) {
      std::vector<double> out;
      for (const auto& v : items) {
        out.push_back(std::holds_alternative<double>(v)
                          ? std::get<double>(v)
                          : static_cast<double>(std::get<int64_t>(v)));
      }
      return out;
    }
    std::vector<std::string> out;
    for (const auto& e : n) out.push_back(e.IsScalar() ? e.Scalar() : YAML::Dump(e));
    return out;
  }
  if (auto v = scalar(n)) return *v;
  return n.IsScalar() ? n.Scalar() : text;
}

std::string to_string(const ParamValue& v) {
  std::ostringstream s;
  std::visit(
      [&](const auto& x) {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, bool>) s << (x ? "true" : "false");
        if constexpr (std::is_same_v<T, int64_t>) s << x;
        if constexpr (std::is_same_v<T, double>) s << format_double(x);
        if constexpr (std::is_same_v<T, std::string>) s << x;
        if constexpr (std::is_same_v<T, std::vector<int64_t>> ||
                      std::is_same_v<T, std::vector<double>> ||
                      std::is_same_v<T, std::vector<std::string>>) {
          s << "[";
          for (std::size_t i = 0; i < x.size(); ++i) {
            if (i) s << ", ";
            if constexpr (std::is_same_v<T, std::vector<double>>) {
              s << format_double(x[i]);
            } else {
              s << x[i];
            }
          }
          s << "]";
        }
      },
      v);
  return s.str();
}

}  // namespace iahrl::graph
