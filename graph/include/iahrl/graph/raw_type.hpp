#pragma once
// Samples of any type as their serialized bytes, for tools that must handle topics whose types
// they were not built with (echo, hz, recording, playback), and a CDR printer driven by a
// type's ros2msg definition text.

#include <cstdint>
#include <string>
#include <vector>

#include <fastdds/dds/topic/TopicDataType.hpp>

namespace iahrl::graph {

// The complete serialized payload, including the 4-byte encapsulation header.
struct RawSample {
  std::vector<uint8_t> data;
};

// A type support that copies payload bytes in and out, registered under any DDS type name.
class RawType : public eprosima::fastdds::dds::TopicDataType {
 public:
  explicit RawType(const std::string& dds_type_name);
  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override;
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override;
  std::function<uint32_t()> getSerializedSizeProvider(void* data) override;
  void* createData() override;
  void deleteData(void* data) override;
  bool getKey(void* data, eprosima::fastrtps::rtps::InstanceHandle_t* handle,
              bool force_md5) override;
};

// Renders an XCDR1 payload (with its header) as YAML, the way `ros2 topic echo` does, using the
// ros2msg `definition` of `root_type` ("pkg/msg/T"). Arrays longer than `max_array` elements are
// cut with "..." (0: never). Throws GraphError for a payload that does not fit the definition.
std::string cdr_to_yaml(const std::string& definition, const std::string& root_type,
                        const std::vector<uint8_t>& payload, std::size_t max_array = 16);

// The same payload as one line of JSON: an object per message, every array in full, NaN and
// infinities as null. Throws GraphError as cdr_to_yaml does.
std::string cdr_to_json(const std::string& definition, const std::string& root_type,
                        const std::vector<uint8_t>& payload);

}  // namespace iahrl::graph
