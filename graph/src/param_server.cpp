#include "iahrl/graph/param_server.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <set>

#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/rtps/common/WriteParams.h>

#include "iahrl/graph/errors.hpp"
#include "iahrl/graph/logger.hpp"
#include "rcl_interfaces/msg/parameter_event.hpp"
#include "rcl_interfaces/srv/describe_parameters.hpp"
#include "rcl_interfaces/srv/get_parameter_types.hpp"
#include "rcl_interfaces/srv/get_parameters.hpp"
#include "rcl_interfaces/srv/list_parameters.hpp"
#include "rcl_interfaces/srv/set_parameters.hpp"
#include "rcl_interfaces/srv/set_parameters_atomically.hpp"

namespace iahrl::graph {

namespace dds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;
namespace ri = rcl_interfaces;

namespace {

// rcl_interfaces/msg/ParameterType
constexpr uint8_t kNotSet = 0, kBool = 1, kInteger = 2, kDouble = 3, kString = 4, kIntegerArray = 7,
                  kDoubleArray = 8, kStringArray = 9;

int64_t wall_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace

uint8_t ros_parameter_type(ParamType t) noexcept {
  switch (t) {
    case ParamType::kBool:
      return kBool;
    case ParamType::kInt:
      return kInteger;
    case ParamType::kDouble:
      return kDouble;
    case ParamType::kString:
      return kString;
    case ParamType::kIntArray:
      return kIntegerArray;
    case ParamType::kDoubleArray:
      return kDoubleArray;
    case ParamType::kStringArray:
      return kStringArray;
  }
  return kNotSet;
}

ri::msg::ParameterValue to_ros(const ParamValue& v) {
  ri::msg::ParameterValue out;
  out.type(ros_parameter_type(type_of(v)));
  std::visit(
      [&](const auto& x) {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, bool>) out.bool_value(x);
        if constexpr (std::is_same_v<T, int64_t>) out.integer_value(x);
        if constexpr (std::is_same_v<T, double>) out.double_value(x);
        if constexpr (std::is_same_v<T, std::string>) out.string_value(x);
        if constexpr (std::is_same_v<T, std::vector<int64_t>>) out.integer_array_value(x);
        if constexpr (std::is_same_v<T, std::vector<double>>) out.double_array_value(x);
        if constexpr (std::is_same_v<T, std::vector<std::string>>) out.string_array_value(x);
      },
      v);
  return out;
}

std::optional<ParamValue> from_ros(const ri::msg::ParameterValue& v) {
  switch (v.type()) {
    case kBool:
      return v.bool_value();
    case kInteger:
      return v.integer_value();
    case kDouble:
      return v.double_value();
    case kString:
      return v.string_value();
    case kIntegerArray:
      return v.integer_array_value();
    case kDoubleArray:
      return v.double_array_value();
    case kStringArray:
      return v.string_array_value();
    default:
      return std::nullopt;
  }
}

ParameterListing list_parameters(const std::vector<std::string>& names,
                                 const std::vector<std::string>& prefixes, uint64_t depth) {
  auto dots = [](std::string_view s) {
    return static_cast<uint64_t>(std::count(s.begin(), s.end(), '.'));
  };
  ParameterListing out;
  for (const std::string& name : names) {
    bool take = prefixes.empty() && (depth == 0 || dots(name) < depth);
    for (const std::string& p : prefixes) {
      if (name == p) take = true;
      if (name.size() > p.size() && name.compare(0, p.size(), p) == 0 && name[p.size()] == '.') {
        const std::string_view below = std::string_view(name).substr(p.size());
        if (depth == 0 || dots(below) < depth) take = true;
      }
    }
    if (!take) continue;
    out.names.push_back(name);
    if (const std::size_t dot = name.rfind('.'); dot != std::string::npos) {
      std::string prefix = name.substr(0, dot);
      if (std::find(out.prefixes.begin(), out.prefixes.end(), prefix) == out.prefixes.end()) {
        out.prefixes.push_back(std::move(prefix));
      }
    }
  }
  return out;
}

namespace {

// The reply readers a reply writer is matched with, so a reply waits (briefly) for discovery
// to match the client's reader, as rmw_fastrtps does: a volatile reply written before then is
// lost.
struct MatchedReaders : dds::DataWriterListener {
  std::mutex mutex;
  std::condition_variable cv;
  std::set<rtps::GUID_t> guids;

  void on_publication_matched(dds::DataWriter*, const dds::PublicationMatchedStatus& s) override {
    const rtps::GUID_t g = rtps::iHandle2GUID(s.last_subscription_handle);
    {
      std::lock_guard lock(mutex);
      if (s.current_count_change > 0) guids.insert(g);
      if (s.current_count_change < 0) guids.erase(g);
    }
    cv.notify_all();
  }
  bool wait_for(const rtps::GUID_t& g, std::chrono::milliseconds timeout) {
    std::unique_lock lock(mutex);
    return cv.wait_for(lock, timeout, [&] { return guids.count(g) > 0; });
  }
};

// One service: its request reader, reply writer and handler.
struct ServiceBase : dds::DataReaderListener {
  virtual ~ServiceBase() = default;
  virtual void drain() = 0;
  dds::DataReader* reader = nullptr;
  dds::DataWriter* writer = nullptr;
  MatchedReaders matched;
  std::atomic<bool> scheduled{false};
  std::atomic<bool>* closed = nullptr;
  std::function<void(std::function<void()>)> post;

  void on_data_available(dds::DataReader*) override {
    if (!scheduled.exchange(true)) post([this] { drain(); });
  }
};

template <class Req, class Resp>
struct Service final : ServiceBase {
  std::function<void(const Req&, Resp&)> handle;

  void drain() override {
    scheduled.store(false);
    Req req;
    dds::SampleInfo info;
    while (!closed->load() && reader->take_next_sample(&req, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      Resp resp;
      handle(req, resp);
      // rmw_fastrtps: reply to the client's reader when the request names one, else to the
      // request's writer, with the request's sequence number.
      rtps::WriteParams params;
      rtps::GUID_t to = info.related_sample_identity.writer_guid();
      if (to == rtps::GUID_t::unknown()) to = info.sample_identity.writer_guid();
      params.related_sample_identity().writer_guid(to);
      params.related_sample_identity().sequence_number(info.sample_identity.sequence_number());
      const bool is_reader = (to.entityId.value[3] & 0x04) != 0;
      if (is_reader && !matched.wait_for(to, std::chrono::milliseconds(500))) {
        Logger("parameters")
            .warn("a parameter client's reply reader is not matched; reply dropped");
        continue;
      }
      writer->write(&resp, params);
    }
  }
};

}  // namespace

struct ParameterServer::Impl {
  dds::Publisher* publisher = nullptr;
  dds::Subscriber* subscriber = nullptr;
  std::string node;
  Parameters* params = nullptr;
  RosDistro distro = RosDistro::kJazzy;
  Hooks hooks;
  std::vector<std::unique_ptr<ServiceBase>> services;
  std::vector<Guid> readers, writers;
  std::atomic<bool> closed{false};

  template <class Req, class Resp>
  void add(const std::string& service, std::function<void(const Req&, Resp&)> handle) {
    const idl::TypeInfo& req_type = idl::MsgTraits<Req>::info();
    const idl::TypeInfo& resp_type = idl::MsgTraits<Resp>::info();
    const std::string path = node == "/" ? "/" + service : node + "/" + service;
    dds::Topic* rq = hooks.topic("rq" + path + "Request", req_type);
    dds::Topic* rr = hooks.topic("rr" + path + "Reply", resp_type);
    auto s = std::make_unique<Service<Req, Resp>>();
    s->handle = std::move(handle);
    s->closed = &closed;
    s->post = hooks.post;
    // rmw_qos_profile_services_default: reliable, volatile, keep last 10.
    dds::DataWriterQos wq = dds::DATAWRITER_QOS_DEFAULT;
    wq.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
    wq.durability().kind = dds::VOLATILE_DURABILITY_QOS;
    wq.history().kind = dds::KEEP_LAST_HISTORY_QOS;
    wq.history().depth = 10;
    wq.data_sharing().off();
    wq.endpoint().history_memory_policy = rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
    wq.user_data().data_vec(endpoint_user_data(resp_type.type_hash, distro));
    s->writer =
        publisher->create_datawriter(rr, wq, &s->matched, dds::StatusMask::publication_matched());
    if (!s->writer) throw GraphError("cannot create the reply writer of " + path);
    dds::DataReaderQos rq_qos = dds::DATAREADER_QOS_DEFAULT;
    rq_qos.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
    rq_qos.durability().kind = dds::VOLATILE_DURABILITY_QOS;
    rq_qos.history().kind = dds::KEEP_LAST_HISTORY_QOS;
    rq_qos.history().depth = 10;
    rq_qos.data_sharing().off();
    rq_qos.endpoint().history_memory_policy = rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
    rq_qos.user_data().data_vec(endpoint_user_data(req_type.type_hash, distro));
    s->reader = subscriber->create_datareader(rq, rq_qos, nullptr);
    if (!s->reader) {
      publisher->delete_datawriter(s->writer);  // its listener is s->matched, going with s
      throw GraphError("cannot create the request reader of " + path);
    }
    s->reader->set_listener(s.get());
    readers.push_back(s->reader->guid());
    writers.push_back(s->writer->guid());
    services.push_back(std::move(s));
  }

  ri::msg::ParameterDescriptor describe(const std::string& name) const {
    ri::msg::ParameterDescriptor d;
    d.name(name);
    const ParamDeclaration* decl = params->declaration(name);
    if (!decl) return d;  // type PARAMETER_NOT_SET
    d.type(ros_parameter_type(decl->type));
    d.read_only(!decl->apply);
    d.description(decl->required ? "required" : "optional, with a default");
    if (!decl->apply) {
      d.additional_constraints(
          "read-only: the component reads it once, when it is constructed (change it in the "
          "bringup or with --set)");
    } else {
      d.additional_constraints("live: applied by the component while it runs");
    }
    return d;
  }

  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (const ParamDeclaration& d : params->declarations()) out.push_back(d.name);
    std::sort(out.begin(), out.end());
    return out;
  }

  void event(const std::vector<std::string>& fresh, const std::vector<std::string>& changed) {
    ri::msg::ParameterEvent e;
    const int64_t t = wall_ns();
    e.stamp().sec(static_cast<int32_t>(t / 1000000000LL));
    e.stamp().nanosec(static_cast<uint32_t>(t % 1000000000LL));
    e.node(node);
    auto fill = [&](const std::vector<std::string>& which, std::vector<ri::msg::Parameter>& into) {
      for (const std::string& n : which) {
        ri::msg::Parameter p;
        p.name(n);
        p.value(to_ros(params->declaration(n)->value));
        into.push_back(std::move(p));
      }
    };
    fill(fresh, e.new_parameters());
    fill(changed, e.changed_parameters());
    hooks.publish_event(e);
  }

  // Sets one parameter from a request; the result says why not.
  ri::msg::SetParametersResult set_one(const ri::msg::Parameter& p) {
    ri::msg::SetParametersResult r;
    const std::optional<ParamValue> v = from_ros(p.value());
    std::optional<std::string> problem;
    if (!v) {
      problem = "parameter '" + p.name() + "': a value of type " +
                std::to_string(p.value().type()) + " cannot be set (no component parameter has it)";
    } else {
      problem = params->set_live(p.name(), *v);
    }
    r.successful(!problem);
    if (problem) r.reason(*problem);
    return r;
  }
};

ParameterServer::ParameterServer(dds::Publisher* publisher, dds::Subscriber* subscriber,
                                 std::string node_fqn, Parameters& params, RosDistro distro,
                                 Hooks hooks)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.publisher = publisher;
  m.subscriber = subscriber;
  m.node = std::move(node_fqn);
  m.params = &params;
  m.distro = distro;
  m.hooks = std::move(hooks);
  try {
    using namespace ri::srv;
    m.add<ListParameters_Request, ListParameters_Response>(
        "list_parameters", [&m](const ListParameters_Request& q, ListParameters_Response& r) {
          ParameterListing l = list_parameters(m.names(), q.prefixes(), q.depth());
          r.result().names(std::move(l.names));
          r.result().prefixes(std::move(l.prefixes));
        });
    m.add<DescribeParameters_Request, DescribeParameters_Response>(
        "describe_parameters",
        [&m](const DescribeParameters_Request& q, DescribeParameters_Response& r) {
          for (const std::string& n : q.names()) r.descriptors().push_back(m.describe(n));
        });
    m.add<GetParameters_Request, GetParameters_Response>(
        "get_parameters", [&m](const GetParameters_Request& q, GetParameters_Response& r) {
          for (const std::string& n : q.names()) {
            const ParamDeclaration* d = m.params->declaration(n);
            r.values().push_back(d ? to_ros(d->value) : ri::msg::ParameterValue{});
          }
        });
    m.add<GetParameterTypes_Request, GetParameterTypes_Response>(
        "get_parameter_types",
        [&m](const GetParameterTypes_Request& q, GetParameterTypes_Response& r) {
          for (const std::string& n : q.names()) {
            const ParamDeclaration* d = m.params->declaration(n);
            r.types().push_back(d ? ros_parameter_type(d->type) : kNotSet);
          }
        });
    m.add<SetParameters_Request, SetParameters_Response>(
        "set_parameters", [&m](const SetParameters_Request& q, SetParameters_Response& r) {
          std::vector<std::string> changed;
          for (const ri::msg::Parameter& p : q.parameters()) {
            r.results().push_back(m.set_one(p));
            if (r.results().back().successful()) changed.push_back(p.name());
          }
          if (!changed.empty()) m.event({}, changed);
        });
    m.add<SetParametersAtomically_Request, SetParametersAtomically_Response>(
        "set_parameters_atomically",
        [&m](const SetParametersAtomically_Request& q, SetParametersAtomically_Response& r) {
          // Every value is checked first; then each is applied, and when a component refuses one
          // the ones applied before it get their old values back.
          for (const ri::msg::Parameter& p : q.parameters()) {
            const std::optional<ParamValue> v = from_ros(p.value());
            std::optional<std::string> problem =
                v ? m.params->check_settable(p.name(), *v)
                  : std::optional<std::string>("parameter '" + p.name() + "': no such value type");
            if (problem) {
              r.result().successful(false);
              r.result().reason(*problem);
              return;
            }
          }
          std::vector<std::pair<std::string, ParamValue>> applied;
          for (const ri::msg::Parameter& p : q.parameters()) {
            const ParamValue old = m.params->declaration(p.name())->value;
            const ri::msg::SetParametersResult one = m.set_one(p);
            if (!one.successful()) {
              for (auto it = applied.rbegin(); it != applied.rend(); ++it) {
                m.params->set_live(it->first, it->second);
              }
              r.result(one);
              return;
            }
            applied.emplace_back(p.name(), old);
          }
          r.result().successful(true);
          std::vector<std::string> changed;
          for (const auto& [name, old] : applied) changed.push_back(name);
          if (!changed.empty()) m.event({}, changed);
        });
  } catch (...) {  // the services made so far: their readers' listeners go with impl_
    shut_down();
    throw;
  }
}

ParameterServer::~ParameterServer() { shut_down(); }

void ParameterServer::shut_down() {
  close();
  for (auto& s : impl_->services) {
    s->reader->set_listener(nullptr);
    impl_->subscriber->delete_datareader(s->reader);
    impl_->publisher->delete_datawriter(s->writer);
  }
  impl_->services.clear();
}

void ParameterServer::close() { impl_->closed.store(true); }

const std::vector<Guid>& ParameterServer::readers() const { return impl_->readers; }
const std::vector<Guid>& ParameterServer::writers() const { return impl_->writers; }

void ParameterServer::announce() { impl_->event(impl_->names(), {}); }

}  // namespace iahrl::graph
