#include "iahrl/graph/bag.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <stdexcept>
#include <string>

#include <yaml-cpp/yaml.h>

#include "iahrl/graph/atomic_file.hpp"
#include "iahrl/graph/mcap.hpp"

namespace iahrl::graph::bag {

namespace fs = std::filesystem;

std::string mcap_file(const std::string& path) {
  std::error_code ec;
  if (fs::is_regular_file(path, ec)) return path;
  if (!fs::is_directory(path, ec))
    throw mcap::McapError(path + ": no such bag (file or directory)");
  std::vector<std::string> found;
  for (const auto& e : fs::directory_iterator(path)) {
    if (e.path().extension() == ".mcap") found.push_back(e.path().string());
  }
  if (found.size() != 1) {
    throw mcap::McapError(path + ": expected one .mcap file in the bag, found " +
                          std::to_string(found.size()));
  }
  return found.front();
}

std::string offered_qos_yaml(bool reliable, bool transient_local) {
  // rmw enums: history 3 = unknown, reliability 1 reliable / 2 best effort, durability
  // 1 transient local / 2 volatile, liveliness 1 automatic; zero durations = default.
  YAML::Emitter e;
  e << YAML::BeginSeq << YAML::BeginMap;
  e << YAML::Key << "history" << YAML::Value << 3;
  e << YAML::Key << "depth" << YAML::Value << 0;
  e << YAML::Key << "reliability" << YAML::Value << (reliable ? 1 : 2);
  e << YAML::Key << "durability" << YAML::Value << (transient_local ? 1 : 2);
  for (const char* d : {"deadline", "lifespan"}) {
    e << YAML::Key << d << YAML::Value << YAML::BeginMap << YAML::Key << "sec" << YAML::Value << 0
      << YAML::Key << "nsec" << YAML::Value << 0 << YAML::EndMap;
  }
  e << YAML::Key << "liveliness" << YAML::Value << 1;
  e << YAML::Key << "liveliness_lease_duration" << YAML::Value << YAML::BeginMap << YAML::Key
    << "sec" << YAML::Value << 0 << YAML::Key << "nsec" << YAML::Value << 0 << YAML::EndMap;
  e << YAML::Key << "avoid_ros_namespace_conventions" << YAML::Value << false;
  e << YAML::EndMap << YAML::EndSeq;
  return e.c_str();
}

void parse_offered_qos(const std::string& yaml, bool& reliable, bool& transient_local) {
  reliable = true;
  transient_local = false;
  try {
    const YAML::Node n = YAML::Load(yaml);
    if (!n.IsSequence() || n.size() == 0) return;
    const YAML::Node q = n[0];
    if (q["reliability"]) {
      const std::string r = q["reliability"].as<std::string>();
      reliable = !(r == "2" || r == "best_effort");
    }
    if (q["durability"]) {
      const std::string d = q["durability"].as<std::string>();
      transient_local = d == "1" || d == "transient_local";
    }
  } catch (const YAML::Exception&) {
  }
}

std::string ros_distro() {
  const char* d = std::getenv("ROS_DISTRO");
  return d && *d ? d : "jazzy";
}

void write_metadata(const std::string& bag_dir, const std::string& mcap_path) {
  mcap::Reader reader(mcap_path);
  const mcap::Summary s = reader.summary();
  const auto& st = s.statistics;
  const uint64_t duration = st.message_count ? st.message_end_time - st.message_start_time : 0;
  std::map<uint16_t, const mcap::Schema*> schemas;
  for (const auto& sc : s.schemas) schemas[sc.id] = &sc;
  const std::string file = fs::path(mcap_path).filename().string();

  YAML::Emitter e;
  e << YAML::BeginMap << YAML::Key << "rosbag2_bagfile_information" << YAML::Value
    << YAML::BeginMap;
  e << YAML::Key << "version" << YAML::Value << 8;
  e << YAML::Key << "storage_identifier" << YAML::Value << "mcap";
  e << YAML::Key << "duration" << YAML::Value << YAML::BeginMap << YAML::Key << "nanoseconds"
    << YAML::Value << duration << YAML::EndMap;
  e << YAML::Key << "starting_time" << YAML::Value << YAML::BeginMap << YAML::Key
    << "nanoseconds_since_epoch" << YAML::Value << st.message_start_time << YAML::EndMap;
  e << YAML::Key << "message_count" << YAML::Value << st.message_count;
  e << YAML::Key << "topics_with_message_count" << YAML::Value << YAML::BeginSeq;
  for (const auto& ch : s.channels) {
    auto count = st.channel_message_counts.find(ch.id);
    auto qos = ch.metadata.find("offered_qos_profiles");
    e << YAML::BeginMap << YAML::Key << "topic_metadata" << YAML::Value << YAML::BeginMap;
    e << YAML::Key << "name" << YAML::Value << ch.topic;
    e << YAML::Key << "type" << YAML::Value
      << (schemas.count(ch.schema_id) ? schemas[ch.schema_id]->name : std::string());
    e << YAML::Key << "serialization_format" << YAML::Value << ch.message_encoding;
    e << YAML::Key << "offered_qos_profiles" << YAML::Value
      << (qos == ch.metadata.end() ? std::string() : qos->second);
    auto hash = ch.metadata.find("topic_type_hash");
    e << YAML::Key << "type_description_hash" << YAML::Value
      << (hash == ch.metadata.end() ? std::string() : hash->second);
    e << YAML::EndMap;
    e << YAML::Key << "message_count" << YAML::Value
      << (count == st.channel_message_counts.end() ? 0 : count->second);
    e << YAML::EndMap;
  }
  e << YAML::EndSeq;
  e << YAML::Key << "compression_format" << YAML::Value << "";
  e << YAML::Key << "compression_mode" << YAML::Value << "";
  e << YAML::Key << "relative_file_paths" << YAML::Value << YAML::BeginSeq << file << YAML::EndSeq;
  e << YAML::Key << "files" << YAML::Value << YAML::BeginSeq << YAML::BeginMap;
  e << YAML::Key << "path" << YAML::Value << file;
  e << YAML::Key << "starting_time" << YAML::Value << YAML::BeginMap << YAML::Key
    << "nanoseconds_since_epoch" << YAML::Value << st.message_start_time << YAML::EndMap;
  e << YAML::Key << "duration" << YAML::Value << YAML::BeginMap << YAML::Key << "nanoseconds"
    << YAML::Value << duration << YAML::EndMap;
  e << YAML::Key << "message_count" << YAML::Value << st.message_count;
  e << YAML::EndMap << YAML::EndSeq;
  e << YAML::Key << "custom_data" << YAML::Value << YAML::BeginMap << YAML::EndMap;
  e << YAML::Key << "ros_distro" << YAML::Value << ros_distro();
  e << YAML::EndMap << YAML::EndMap;

  const fs::path out = fs::path(bag_dir) / "metadata.yaml";
  try {
    write_file_atomic(out, std::string(e.c_str()) + "\n");
  } catch (const std::runtime_error& err) {
    throw mcap::McapError(err.what());
  }
}

}  // namespace iahrl::graph::bag
