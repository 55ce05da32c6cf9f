// `iahrl node list`, `iahrl topic list|echo|hz`: a live domain seen through DDS discovery and
// ros_discovery_info, so ROS 2 nodes show up beside ours.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <mutex>
#include <set>
#include <thread>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "cli.hpp"
#include "iahrl/graph/errors.hpp"
#include "iahrl/graph/naming.hpp"
#include "iahrl/graph/probe.hpp"
#include "iahrl/graph/raw_type.hpp"
#include "iahrl/graph/transport.hpp"
#include "iahrl/idl/type_info.hpp"

namespace iahrl::cli {

namespace dds = eprosima::fastdds::dds;
using graph::DiscoveredEndpoint;
using graph::GraphProbe;

namespace {

graph::RosDistro distro_from_env() {
  const char* d = std::getenv("ROS_DISTRO");
  return d && std::string(d) == "humble" ? graph::RosDistro::kHumble : graph::RosDistro::kJazzy;
}

std::unique_ptr<GraphProbe> make_probe() {
  return std::make_unique<GraphProbe>(graph::domain_id_from_env(), /*loopback_only=*/false,
                                      distro_from_env());
}

void sleep_s(double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); }

// The writers of a ROS topic, waiting up to `timeout_s` for the first to be discovered.
std::vector<DiscoveredEndpoint> writers_of(GraphProbe& probe, const std::string& topic,
                                           double timeout_s) {
  const std::string dds_name = graph::dds_topic(topic);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (true) {
    std::vector<DiscoveredEndpoint> out;
    for (const auto& e : probe.endpoints()) {
      if (e.writer && e.dds_topic == dds_name) out.push_back(e);
    }
    if (!out.empty() || std::chrono::steady_clock::now() > deadline) return out;
    sleep_s(0.05);
  }
}

// A reader of raw payloads on `topic`, QoS matched to its writers as `ros2 topic echo` does:
// reliable / transient local only when every writer is.
struct RawReader : dds::DataReaderListener {
  RawReader(GraphProbe& probe, const std::string& topic, const std::vector<DiscoveredEndpoint>& w)
      : participant(probe.participant()), type_name(w.front().dds_type) {
    dds::TypeSupport ts(new graph::RawType(type_name));
    ts.register_type(participant);
    dds::Topic* t =
        participant->create_topic(graph::dds_topic(topic), type_name, dds::TOPIC_QOS_DEFAULT);
    if (!t) throw graph::GraphError("cannot create topic " + topic + " with type " + type_name);
    dds::DataReaderQos q = dds::DATAREADER_QOS_DEFAULT;
    const bool reliable = std::all_of(w.begin(), w.end(), [](auto& e) { return e.reliable; });
    const bool latched = std::all_of(w.begin(), w.end(), [](auto& e) { return e.transient_local; });
    q.reliability().kind =
        reliable ? dds::RELIABLE_RELIABILITY_QOS : dds::BEST_EFFORT_RELIABILITY_QOS;
    q.durability().kind =
        latched ? dds::TRANSIENT_LOCAL_DURABILITY_QOS : dds::VOLATILE_DURABILITY_QOS;
    q.history().kind = dds::KEEP_LAST_HISTORY_QOS;
    q.history().depth = 100;
    q.endpoint().history_memory_policy =
        eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
    q.data_sharing().off();
    subscriber = participant->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
    reader = subscriber->create_datareader(t, q, this);
    if (!reader) throw graph::GraphError("cannot create a reader on " + topic);
    topic_entity = t;
  }

  // The reader goes before its listener does: a sample arriving between this object's end and
  // the probe's would otherwise call on_data_available on a destroyed listener (seen as a SEGV in
  // Fast DDS's receive thread under ASan, after `topic echo --count` had printed its samples).
  ~RawReader() override {
    if (reader) {
      reader->set_listener(nullptr);
      subscriber->delete_datareader(reader);
    }
    if (subscriber) participant->delete_subscriber(subscriber);
    if (topic_entity) participant->delete_topic(topic_entity);
  }
  RawReader(const RawReader&) = delete;
  RawReader& operator=(const RawReader&) = delete;

  void on_data_available(dds::DataReader* r) override {
    graph::RawSample s;
    dds::SampleInfo info;
    while (r->take_next_sample(&s, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      std::lock_guard lock(mutex);
      // The writer's timestamp: a burst delivered at once (a retransmission, a late match)
      // does not distort the rate.
      arrivals.push_back(info.source_timestamp.to_ns());
      samples.push_back(std::move(s.data));
    }
  }

  dds::DomainParticipant* participant;
  std::string type_name;
  dds::Topic* topic_entity = nullptr;
  dds::Subscriber* subscriber = nullptr;
  dds::DataReader* reader = nullptr;
  std::mutex mutex;
  std::vector<std::vector<uint8_t>> samples;
  std::vector<int64_t> arrivals;  // source timestamps, ns
};

}  // namespace

int node_list(double wait_s) {
  auto probe = make_probe();
  sleep_s(wait_s);
  std::set<std::string> names;
  for (const auto& p : probe->nodes()) {
    for (const auto& n : p.nodes) {
      if (!n.name.empty() && n.name[0] != '_') names.insert(graph::node_fqn(n.ns, n.name));
    }
  }
  for (const auto& n : names) std::printf("%s\n", n.c_str());
  return 0;
}

int topic_list(double wait_s, bool types) {
  auto probe = make_probe();
  sleep_s(wait_s);
  std::map<std::string, std::set<std::string>> topics;
  for (const auto& e : probe->endpoints()) {
    const std::string ros = graph::ros_topic(e.dds_topic);
    if (!ros.empty()) topics[ros].insert(graph::ros_type(e.dds_type));
  }
  for (const auto& [topic, ts] : topics) {
    std::string line = topic;
    if (types) {
      line += " [";
      for (auto it = ts.begin(); it != ts.end(); ++it) line += (it == ts.begin() ? "" : ", ") + *it;
      line += "]";
    }
    std::printf("%s\n", line.c_str());
  }
  return 0;
}

int topic_echo(const std::string& topic, int count, double timeout_s, bool full) {
  auto probe = make_probe();
  const auto writers = writers_of(*probe, topic, timeout_s);
  if (writers.empty()) {
    std::fprintf(stderr, "iahrl topic echo: no publisher on %s within %.1f s\n", topic.c_str(),
                 timeout_s);
    return 1;
  }
  RawReader reader(*probe, topic, writers);
  const idl::TypeInfo* info = idl::find_type(reader.type_name);
  int printed = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (count <= 0 || printed < count) {
    std::vector<std::vector<uint8_t>> batch;
    {
      std::lock_guard lock(reader.mutex);
      batch.swap(reader.samples);
    }
    if (batch.empty()) {
      if (count > 0 && std::chrono::steady_clock::now() > deadline) {
        std::fprintf(stderr, "iahrl topic echo: %d of %d samples on %s within %.1f s\n", printed,
                     count, topic.c_str(), timeout_s);
        return 1;
      }
      sleep_s(0.01);
      continue;
    }
    for (const auto& payload : batch) {
      if (count > 0 && printed >= count) break;
      if (info) {
        std::printf(
            "%s---\n",
            graph::cdr_to_yaml(info->definition, info->ros_name, payload, full ? 0 : 16).c_str());
      } else {
        std::printf("<%zu bytes of %s; type unknown to this build>\n---\n", payload.size(),
                    graph::ros_type(reader.type_name).c_str());
      }
      std::fflush(stdout);
      ++printed;
    }
  }
  return 0;
}

int topic_hz(const std::string& topic, double duration_s, double timeout_s) {
  auto probe = make_probe();
  const auto writers = writers_of(*probe, topic, timeout_s);
  if (writers.empty()) {
    std::fprintf(stderr, "iahrl topic hz: no publisher on %s within %.1f s\n", topic.c_str(),
                 timeout_s);
    return 1;
  }
  RawReader reader(*probe, topic, writers);
  const auto start = std::chrono::steady_clock::now();
  std::size_t reported = 0;
  while (duration_s <= 0 ||
         std::chrono::steady_clock::now() - start < std::chrono::duration<double>(duration_s)) {
    sleep_s(1.0);
    std::vector<int64_t> t;
    {
      std::lock_guard lock(reader.mutex);
      t = reader.arrivals;
      reader.samples.clear();
    }
    if (t.size() < 2 || t.size() == reported) {
      std::printf("no new messages\n");
      continue;
    }
    reported = t.size();
    std::vector<double> dt;
    for (std::size_t i = 1; i < t.size(); ++i) {
      dt.push_back(static_cast<double>(t[i] - t[i - 1]) * 1e-9);
    }
    double mean = 0, var = 0;
    for (double d : dt) mean += d;
    mean /= static_cast<double>(dt.size());
    for (double d : dt) var += (d - mean) * (d - mean);
    var /= static_cast<double>(dt.size());
    std::printf("average rate: %.3f\n\tmin: %.3fs max: %.3fs std dev: %.5fs window: %zu\n",
                1.0 / mean, *std::min_element(dt.begin(), dt.end()),
                *std::max_element(dt.begin(), dt.end()), std::sqrt(var), t.size());
    std::fflush(stdout);
  }
  return reported >= 2 ? 0 : 1;
}

}  // namespace iahrl::cli
