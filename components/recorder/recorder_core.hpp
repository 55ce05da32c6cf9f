#pragma once
// The recorder's core: which topics to record, and a bag being written (an MCAP file in the
// ROS 2 profile plus metadata.yaml). No DDS here: the component feeds it payloads.

#include <cstdint>
#include <optional>
#include <regex>
#include <string>
#include <vector>

#include "iahrl/graph/mcap.hpp"

namespace recorder {

// All topics, or those listed, or those matching a regex (ECMAScript, whole name).
class TopicFilter {
 public:
  TopicFilter(std::vector<std::string> topics, const std::string& regex);
  bool accepts(const std::string& topic) const;

 private:
  std::vector<std::string> topics_;
  std::optional<std::regex> regex_;
};

class Recording {
 public:
  // Creates `bag_dir` (which must not hold a bag yet) and <name>_0.mcap in it. Throws
  // iahrl::graph::mcap::McapError naming the path and the reason.
  Recording(const std::string& bag_dir, iahrl::graph::mcap::Compression compression,
            std::size_t chunk_size);
  ~Recording();

  // A channel for `topic` of ROS type `type`; `definition` is the ros2msg schema text (empty
  // when the type is unknown here), `type_hash` its RIHS01 hash (channel metadata
  // topic_type_hash, as rosbag2 writes it; "" when unknown). One schema per type.
  uint16_t add_topic(const std::string& topic, const std::string& type,
                     const std::string& definition, bool reliable, bool transient_local,
                     const std::string& type_hash = "");
  // Throws McapError on an I/O error; everything up to the last completed chunk stays readable.
  void write(uint16_t channel, uint64_t log_time_ns, uint64_t publish_time_ns,
             const std::vector<uint8_t>& payload);
  // Closes the MCAP file and writes metadata.yaml. Idempotent.
  void close();

  uint64_t messages() const { return writer_.statistics().message_count; }
  const std::string& mcap_path() const { return writer_.path(); }

 private:
  std::string dir_;
  iahrl::graph::mcap::Writer writer_;
  std::vector<std::pair<std::string, uint16_t>> schemas_;  // type -> schema id
  std::vector<uint32_t> sequence_;                         // per channel
  bool closed_ = false;
};

}  // namespace recorder
