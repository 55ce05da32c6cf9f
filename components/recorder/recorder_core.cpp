#include "recorder_core.hpp"

#include <algorithm>
#include <filesystem>

#include "iahrl/graph/bag.hpp"

namespace recorder {

namespace fs = std::filesystem;
namespace mcap = iahrl::graph::mcap;

TopicFilter::TopicFilter(std::vector<std::string> topics, const std::string& regex)
    : topics_(std::move(topics)) {
  if (!regex.empty()) {
    try {
      regex_.emplace(regex, std::regex::ECMAScript);
    } catch (const std::regex_error& e) {
      throw std::invalid_argument("regex '" + regex + "' is invalid: " + e.what());
    }
  }
}

bool TopicFilter::accepts(const std::string& topic) const {
  if (topics_.empty() && !regex_) return true;
  if (std::find(topics_.begin(), topics_.end(), topic) != topics_.end()) return true;
  return regex_ && std::regex_match(topic, *regex_);
}

namespace {
// Creates the bag directory and names its MCAP file; refuses to overwrite a bag.
std::string prepare(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw mcap::McapError(dir + ": cannot create the bag directory: " + ec.message());
  if (fs::exists(fs::path(dir) / "metadata.yaml")) {
    throw mcap::McapError(dir + ": a bag exists there already");
  }
  return (fs::path(dir) / (fs::path(dir).filename().string() + "_0.mcap")).string();
}
}  // namespace

Recording::Recording(const std::string& bag_dir, mcap::Compression compression,
                     std::size_t chunk_size)
    : dir_(bag_dir), writer_(prepare(bag_dir), {"ros2", compression, chunk_size}) {}

Recording::~Recording() {
  try {
    close();
  } catch (...) {
  }
}

uint16_t Recording::add_topic(const std::string& topic, const std::string& type,
                              const std::string& definition, bool reliable, bool transient_local,
                              const std::string& type_hash) {
  uint16_t schema = 0;
  for (const auto& [t, id] : schemas_) {
    if (t == type) schema = id;
  }
  if (schema == 0) {
    schema = writer_.add_schema(type, "ros2msg", definition);
    schemas_.push_back({type, schema});
  }
  const uint16_t channel = writer_.add_channel(
      schema, topic, "cdr",
      {{"offered_qos_profiles", iahrl::graph::bag::offered_qos_yaml(reliable, transient_local)},
       {"topic_type_hash", type_hash}});
  if (sequence_.size() <= channel) sequence_.resize(channel + 1, 0);
  return channel;
}

void Recording::write(uint16_t channel, uint64_t log_time_ns, uint64_t publish_time_ns,
                      const std::vector<uint8_t>& payload) {
  writer_.write({channel, ++sequence_[channel], log_time_ns, publish_time_ns, payload.data(),
                 payload.size()});
}

void Recording::close() {
  if (closed_) return;
  closed_ = true;
  writer_.close();
  iahrl::graph::bag::write_metadata(dir_, writer_.path());
}

}  // namespace recorder
