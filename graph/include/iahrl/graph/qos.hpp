#pragma once
// QoS profiles with ROS 2's meaning (rmw_qos_profile_*), mapped onto Fast DDS entity QoS.

#include <cstdint>
#include <string>

namespace eprosima::fastdds::dds {
class DataWriterQos;
class DataReaderQos;
}  // namespace eprosima::fastdds::dds

namespace iahrl::graph {

struct Qos {
  enum class Reliability : uint8_t { kReliable, kBestEffort };
  enum class Durability : uint8_t { kVolatile, kTransientLocal };
  enum class History : uint8_t { kKeepLast, kKeepAll };

  Reliability reliability = Reliability::kReliable;
  Durability durability = Durability::kVolatile;
  History history = History::kKeepLast;
  uint32_t depth = 10;

  // rmw_qos_profile_default: reliable, volatile, keep last 10.
  static Qos ros_default() { return {}; }
  // rmw_qos_profile_sensor_data: best effort, volatile, keep last 5.
  static Qos sensor_data() {
    return {Reliability::kBestEffort, Durability::kVolatile, History::kKeepLast, 5};
  }
  // Latched state (maps, task descriptions): reliable, transient local, keep last 1.
  static Qos latched() {
    return {Reliability::kReliable, Durability::kTransientLocal, History::kKeepLast, 1};
  }
  Qos& keep_last(uint32_t n) {
    history = History::kKeepLast;
    depth = n;
    return *this;
  }

  bool operator==(const Qos&) const = default;
  std::string to_string() const;  // "reliable, volatile, keep_last(10)"
};

// How samples of plain types travel between processes of one host (dds_perf_anchors.md §5.1):
// Fast DDS 2.9 copies every in-process sample when data sharing is on, and loans with data
// sharing off share one payload pool in-process. So data sharing is for topics that cross
// containers, and off for topics that stay in one.
enum class DataSharing : uint8_t { kOff, kOn };

// Fills Fast DDS QoS for one of our endpoints. Both sides use PREALLOCATED_WITH_REALLOC so an
// in-process writer and reader share one payload pool. `loans` adds spare samples for loans.
void apply(const Qos& qos, DataSharing ds, bool loans, eprosima::fastdds::dds::DataWriterQos& out);
void apply(const Qos& qos, DataSharing ds, eprosima::fastdds::dds::DataReaderQos& out);

}  // namespace iahrl::graph
