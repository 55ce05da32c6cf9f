// `iahrl bag record|info|play|reindex`: rosbag2-compatible MCAP bags, as `ros2 bag` does.

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <map>
#include <thread>

#include <yaml-cpp/yaml.h>

#include "cli.hpp"
#include "iahrl/graph/bag.hpp"
#include "iahrl/graph/container.hpp"
#include "iahrl/graph/mcap.hpp"
#include "iahrl/graph/naming.hpp"
#include "iahrl/graph/raw_type.hpp"
#include "iahrl/graph/transport.hpp"
#include "iahrl/idl/type_info.hpp"
#include "rosgraph_msgs/msg/clock.hpp"

namespace iahrl::cli {

namespace fs = std::filesystem;
namespace mcap = graph::mcap;

namespace {

graph::ContainerOptions tool_options(const std::string& name) {
  graph::ContainerOptions o;
  o.name = name;
  o.domain_id = graph::domain_id_from_env();
  o.localhost_only = /*loopback_only=*/false;
  const char* d = std::getenv("ROS_DISTRO");
  o.distro = d && std::string(d) == "humble" ? graph::RosDistro::kHumble : graph::RosDistro::kJazzy;
  return o;
}

std::string format_time(uint64_t ns) {
  const std::time_t s = static_cast<std::time_t>(ns / 1000000000ULL);
  char buf[64];
  std::strftime(buf, sizeof(buf), "%b %e %Y %H:%M:%S", std::localtime(&s));
  char out[96];
  std::snprintf(out, sizeof(out), "%s.%03llu (%llu.%09llu)", buf,
                static_cast<unsigned long long>((ns / 1000000ULL) % 1000),
                static_cast<unsigned long long>(ns / 1000000000ULL),
                static_cast<unsigned long long>(ns % 1000000000ULL));
  return out;
}

std::atomic<bool> g_stop{false};
void on_stop(int) { g_stop = true; }

}  // namespace

int bag_record(const std::string& out, const std::vector<std::string>& topics,
               const std::string& regex, const std::string& compression, double duration_s,
               int64_t chunk_size) {
  graph::ComponentSpec spec;
  spec.plugin = "recorder::McapRecorder";
  spec.name = "iahrl_bag_recorder";
  spec.location = "iahrl bag record";
  YAML::Node list(YAML::NodeType::Sequence);
  for (const auto& t : topics) list.push_back(t);
  spec.params.set("output", YAML::Node(out), "--output");
  if (!topics.empty()) spec.params.set("topics", list, "topics");
  if (!regex.empty()) spec.params.set("regex", YAML::Node(regex), "--regex");
  spec.params.set("compression", YAML::Node(compression), "--compression");
  spec.params.set("duration_s", YAML::Node(duration_s), "--duration");
  spec.params.set("chunk_size_bytes", YAML::Node(chunk_size), "--chunk-size");
  return graph::run_components(tool_options("iahrl_bag_record"), {spec},
                               graph::PluginIndex::load_default());
}

int bag_info(const std::string& bag) {
  const std::string file = graph::bag::mcap_file(bag);
  mcap::Reader reader(file);
  const mcap::Summary s = reader.summary();
  const auto& st = s.statistics;
  std::map<uint16_t, std::string> types;
  for (const auto& sc : s.schemas) types[sc.id] = sc.name;
  const double duration =
      st.message_count ? (st.message_end_time - st.message_start_time) * 1e-9 : 0;
  std::printf("Files:             %s\n", file.c_str());
  std::printf("Bag size:          %.1f KiB\n", static_cast<double>(fs::file_size(file)) / 1024.0);
  std::printf("Storage id:        mcap (profile %s)\n", reader.profile().c_str());
  std::printf("Summary:           %s\n",
              s.has_summary ? "intact"
              : s.truncated ? "missing: the file ends inside a record (run `iahrl bag reindex`)"
                            : "missing (run `iahrl bag reindex`)");
  std::printf("Duration:          %.3fs\n", duration);
  if (st.message_count) {
    std::printf("Start:             %s\n", format_time(st.message_start_time).c_str());
    std::printf("End:               %s\n", format_time(st.message_end_time).c_str());
  }
  std::printf("Messages:          %llu\n", static_cast<unsigned long long>(st.message_count));
  std::printf("Chunks:            %u\n", st.chunk_count);
  std::printf("Topic information:");
  bool first = true;
  for (const auto& ch : s.channels) {
    auto n = st.channel_message_counts.find(ch.id);
    std::printf(
        "%s Topic: %s | Type: %s | Count: %llu | Serialization Format: %s\n",
        first ? "" : "                  ", ch.topic.c_str(), types[ch.schema_id].c_str(),
        static_cast<unsigned long long>(n == st.channel_message_counts.end() ? 0 : n->second),
        ch.message_encoding.c_str());
    first = false;
  }
  if (first) std::printf("\n");
  return 0;
}

int bag_echo(const std::string& bag, const std::vector<std::string>& only, bool json, bool full) {
  const std::string file = graph::bag::mcap_file(bag);
  mcap::Reader reader(file);
  const mcap::Summary s = reader.summary();
  // Each channel's type and definition: the bag's own schema (so a bag of types this build does
  // not know still prints), else this build's definition of the type.
  struct Type {
    std::string name, definition;
  };
  std::map<uint16_t, Type> schemas;
  for (const auto& sc : s.schemas) {
    Type t{sc.name, sc.encoding == "ros2msg" ? sc.data : std::string()};
    if (t.definition.empty())
      if (const idl::TypeInfo* info = idl::find_type(sc.name)) t.definition = info->definition;
    schemas[sc.id] = t;
  }
  std::map<std::string, bool> seen;
  for (const auto& t : only) seen[t] = false;
  uint64_t printed = 0;
  reader.for_each_message([&](const mcap::Channel& ch, const mcap::Message& m) {
    if (!only.empty()) {
      auto it = seen.find(ch.topic);
      if (it == seen.end()) return;
      it->second = true;
    }
    const Type& type = schemas[ch.schema_id];
    const std::vector<uint8_t> payload(m.data, m.data + m.size);
    const bool decodable = ch.message_encoding == "cdr" && !type.definition.empty();
    if (json) {
      std::string line = "{\"topic\":\"" + ch.topic + "\",\"type\":\"" + type.name +
                         "\",\"log_time_ns\":" + std::to_string(m.log_time) +
                         ",\"publish_time_ns\":" + std::to_string(m.publish_time) + ",\"msg\":";
      line += decodable ? graph::cdr_to_json(type.definition, type.name, payload)
                        : std::string("null,\"bytes\":") + std::to_string(m.size);
      std::printf("%s}\n", line.c_str());
    } else {
      std::printf("# %s [%s] log_time %llu\n", ch.topic.c_str(), type.name.c_str(),
                  static_cast<unsigned long long>(m.log_time));
      if (decodable)
        std::printf("%s---\n",
                    graph::cdr_to_yaml(type.definition, type.name, payload, full ? 0 : 16).c_str());
      else
        std::printf("<%zu bytes; no ros2msg definition of %s>\n---\n", m.size, type.name.c_str());
    }
    ++printed;
  });
  for (const auto& [topic, found] : seen)
    if (!found)
      std::fprintf(stderr, "iahrl bag echo: no message on %s in %s\n", topic.c_str(), file.c_str());
  return printed > 0 || (only.empty() && s.statistics.message_count == 0) ? 0 : 1;
}

int bag_reindex(const std::string& bag) {
  const std::string file = graph::bag::mcap_file(bag);
  const uint64_t kept = mcap::reindex(file);
  const std::string dir = fs::is_directory(bag) ? bag : fs::path(file).parent_path().string();
  graph::bag::write_metadata(dir, file);
  std::printf("reindexed %s: %llu messages, summary and %s/metadata.yaml rebuilt\n", file.c_str(),
              static_cast<unsigned long long>(kept), dir.c_str());
  return 0;
}

int bag_play(const std::string& bag, double rate, bool loop, const std::vector<std::string>& only,
             double delay_s, bool clock) {
  if (rate <= 0) throw mcap::McapError("--rate must be positive");
  const std::string file = graph::bag::mcap_file(bag);
  mcap::Reader reader(file);
  const mcap::Summary s = reader.summary();
  std::map<uint16_t, std::string> types;
  for (const auto& sc : s.schemas) types[sc.id] = sc.name;

  std::signal(SIGINT, on_stop);
  std::signal(SIGTERM, on_stop);
  graph::Container container(tool_options("iahrl_bag_player"), graph::PluginIndex::load_default());
  graph::Context& ctx = container.make_context("iahrl_bag_player");
  std::map<uint16_t, graph::SerializedWriterPort*> writers;
  for (const auto& ch : s.channels) {
    if (!only.empty() && std::find(only.begin(), only.end(), ch.topic) == only.end()) continue;
    bool reliable = true, latched = false;
    auto qos_text = ch.metadata.find("offered_qos_profiles");
    if (qos_text != ch.metadata.end())
      graph::bag::parse_offered_qos(qos_text->second, reliable, latched);
    graph::Qos qos = reliable ? graph::Qos::ros_default() : graph::Qos::sensor_data();
    if (latched) qos = graph::Qos::latched();
    writers[ch.id] = &ctx.publisher_serialized(ch.topic, types[ch.schema_id], qos);
  }
  auto clock_pub = ctx.publisher<rosgraph_msgs::msg::Clock>("/clock", graph::Qos::ros_default());
  // Discovery takes a moment; ros2 bag play has --delay for the same reason.
  std::this_thread::sleep_for(std::chrono::duration<double>(delay_s));

  uint64_t played = 0;
  do {
    bool started = false;
    uint64_t first = 0;
    const auto t0 = std::chrono::steady_clock::now();
    reader.for_each_message([&](const mcap::Channel& ch, const mcap::Message& m) {
      if (g_stop) return;
      auto w = writers.find(ch.id);
      if (w == writers.end()) return;
      if (!started) {
        started = true;
        first = m.log_time;
      }
      const auto due = t0 + std::chrono::nanoseconds(static_cast<int64_t>(
                                static_cast<double>(m.log_time - first) / rate));
      std::this_thread::sleep_until(due);
      if (clock) {
        rosgraph_msgs::msg::Clock c;
        c.clock().sec(static_cast<int32_t>(m.log_time / 1000000000ULL));
        c.clock().nanosec(static_cast<uint32_t>(m.log_time % 1000000000ULL));
        clock_pub.publish(c);
      }
      w->second->publish(std::vector<uint8_t>(m.data, m.data + m.size));
      ++played;
    });
  } while (loop && !g_stop);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // let reliable writers deliver
  std::printf("played %llu messages from %s\n", static_cast<unsigned long long>(played),
              file.c_str());
  return 0;
}

}  // namespace iahrl::cli
