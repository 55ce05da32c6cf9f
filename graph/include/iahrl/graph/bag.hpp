#pragma once
// rosbag2-compatible bags: a directory holding <name>_0.mcap and a metadata.yaml (rosbag2
// metadata version 5, which Humble, Iron and Jazzy all read; ros2_conventions.md §7).

#include <cstdint>
#include <string>

namespace iahrl::graph::bag {

// The MCAP file of a bag: `path` itself when it is a file, else the single *.mcap in the
// directory. Throws mcap::McapError when there is none or several.
std::string mcap_file(const std::string& path);

// offered_qos_profiles as rosbag2 Humble writes it: a YAML list with integer enums (history
// unknown, depth 0, as discovery reports them).
std::string offered_qos_yaml(bool reliable, bool transient_local);
// Reliability and durability back from such a string (defaults: reliable, volatile).
void parse_offered_qos(const std::string& yaml, bool& reliable, bool& transient_local);

// Writes <bag_dir>/metadata.yaml from the MCAP file's summary. Throws on I/O errors.
void write_metadata(const std::string& bag_dir, const std::string& mcap_path);

}  // namespace iahrl::graph::bag
