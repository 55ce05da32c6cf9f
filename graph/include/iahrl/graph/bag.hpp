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

// The distro a bag says it was recorded with: $ROS_DISTRO as rosbag2 takes it, else "jazzy"
// (the conventions this build follows).
std::string ros_distro();

// Writes <bag_dir>/metadata.yaml from the MCAP file's summary: rosbag2's version 8 (the last
// with offered_qos_profiles as a string, read by Humble-era tools and Jazzy alike), with each
// topic's type_description_hash (the channel's topic_type_hash), custom_data and ros_distro.
// Throws on I/O errors.
void write_metadata(const std::string& bag_dir, const std::string& mcap_path);

}  // namespace iahrl::graph::bag
