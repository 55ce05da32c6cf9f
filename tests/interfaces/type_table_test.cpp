// The interface pipeline: ROS 2 names, plain layouts equal to XCDR1, ros2msg definitions.

#include <algorithm>
#include <memory>
#include <string>

#include <gtest/gtest.h>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <fastdds/rtps/common/SerializedPayload.h>

#include "geometry_msgs/msg/Quaternion.h"
#include "iahrl/idl/type_info.hpp"
#include "iahrl/testing/pattern.hpp"
#include "iahrl_msgs/msg/EgoState.h"

namespace iahrl::idl {
std::span<const TypeInfo> types_of_iahrl_test_msgs();
std::span<const TypeInfo> types_of_rmw_dds_common_humble();
}  // namespace iahrl::idl

namespace {

using iahrl::idl::find_type;
using iahrl::idl::TypeInfo;

const char* const kHotPath[] = {"iahrl_msgs/msg/EgoState",         "iahrl_msgs/msg/ObjectArray",
                                "iahrl_msgs/msg/PredictedObjects", "iahrl_msgs/msg/Behaviors",
                                "iahrl_msgs/msg/Decision",         "iahrl_msgs/msg/ControlCommand"};

const TypeInfo& get(const char* name) {
  const TypeInfo* t = find_type(name);
  if (!t) throw std::runtime_error(std::string("unknown type ") + name);
  return *t;
}

TEST(TypeTable, EveryPlainTypeMatchesItsCdrSize) {
  std::size_t plain = 0;
  for (const TypeInfo* t : iahrl::idl::all_types()) {
    if (!t->plain) continue;
    ++plain;
    EXPECT_NO_THROW(iahrl::idl::check_plain_layout(*t)) << t->ros_name;
  }
  EXPECT_GE(plain, 15u);
}

TEST(TypeTable, HotPathTypesArePlainWithoutAnyPadding) {
  for (const char* name : kHotPath) {
    const TypeInfo& t = get(name);
    ASSERT_TRUE(t.plain) << name;
    std::size_t leaves = 0;
    for (const auto& f : t.fields) leaves += iahrl::idl::prim_size(f.prim) * f.count;
    EXPECT_EQ(leaves, t.cpp_size) << name << " has padding";
    EXPECT_EQ(t.cpp_size, t.cdr_size) << name;
  }
}

TEST(TypeTable, SerializedBytesEqualTheSampleMemory) {
  // What a loaned write sends (the raw sample) is exactly what the serializer produces.
  for (const char* name : kHotPath) {
    const TypeInfo& t = get(name);
    std::unique_ptr<eprosima::fastdds::dds::TopicDataType> type(t.make_type());
    void* sample = type->createData();
    iahrl::testing::fill_pattern(t, sample, t.cpp_size, 3);
    eprosima::fastrtps::rtps::SerializedPayload_t payload(type->m_typeSize);
    ASSERT_TRUE(type->serialize(sample, &payload)) << name;
    ASSERT_GE(payload.length, 4 + t.cdr_size) << name;
    EXPECT_EQ(payload.data[1], 1) << name << ": little-endian CDR";
    EXPECT_EQ(0, std::memcmp(payload.data + 4, sample, t.cdr_size)) << name;
    type->deleteData(sample);
  }
}

TEST(TypeTable, RegistersRos2DdsNames) {
  const TypeInfo& header = get("std_msgs/msg/Header");
  EXPECT_STREQ(header.dds_name, "std_msgs::msg::dds_::Header_");
  EXPECT_FALSE(header.plain);
  EXPECT_EQ(&header, find_type("std_msgs::msg::dds_::Header_"));
  for (const TypeInfo* t : iahrl::idl::all_types()) {
    std::unique_ptr<eprosima::fastdds::dds::TopicDataType> type(t->make_type());
    EXPECT_STREQ(type->getName(), t->dds_name);
  }
  EXPECT_EQ(find_type("no_such/msg/Type"), nullptr);
}

TEST(TypeTable, StandardPackagesArePresent) {
  for (const char* name :
       {"builtin_interfaces/msg/Time", "builtin_interfaces/msg/Duration", "std_msgs/msg/Header",
        "geometry_msgs/msg/Point", "geometry_msgs/msg/Quaternion", "geometry_msgs/msg/Pose",
        "geometry_msgs/msg/PoseStamped", "geometry_msgs/msg/Twist", "geometry_msgs/msg/Vector3",
        "nav_msgs/msg/Path", "rosgraph_msgs/msg/Clock", "rmw_dds_common/msg/Gid",
        "rmw_dds_common/msg/NodeEntitiesInfo", "rmw_dds_common/msg/ParticipantEntitiesInfo"}) {
    EXPECT_NE(find_type(name), nullptr) << name;
  }
  EXPECT_EQ(get("builtin_interfaces/msg/Time").cdr_size, 8u);
  EXPECT_EQ(get("geometry_msgs/msg/Pose").cdr_size, 56u);
  geometry_msgs::msg::Quaternion q;
  EXPECT_EQ(q.w(), 1.0) << "the .msg default of w";
}

// RIHS01 hashes (REP 2011) of the standard types, as ROS 2 Jazzy's
// rosidl_generator_type_description computes them; the values as committed in the public
// RosLibRust/roslibrust repository (roslibrust_test/src/ros2.rs and
// roslibrust_codegen/assets/String.json, Jazzy interfaces).
TEST(TypeTable, TypeHashesAreJazzysByteForByte) {
  const std::pair<const char*, const char*> jazzy[] = {
      {"std_msgs/msg/String",
       "RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18"},
      {"std_msgs/msg/Header",
       "RIHS01_f49fb3ae2cf070f793645ff749683ac6b06203e41c891e17701b1cb597ce6a01"},
      {"builtin_interfaces/msg/Time",
       "RIHS01_b106235e25a4c5ed35098aa0a61a3ee9c9b18d197f398b0e4206cea9acf9c197"},
      {"builtin_interfaces/msg/Duration",
       "RIHS01_e8d009f659816f758b75334ee1a9ca5b5c0b859843261f14c7f937349599d93b"},
      {"geometry_msgs/msg/Twist",
       "RIHS01_9c45bf16fe0983d80e3cfe750d6835843d265a9a6c46bd2e609fcddde6fb8d2a"},
      {"geometry_msgs/msg/Vector3",
       "RIHS01_cc12fe83e4c02719f1ce8070bfd14aecd40f75a96696a67a2a1f37f7dbb0765d"},
      {"geometry_msgs/msg/Pose",
       "RIHS01_d501954e9476cea2996984e812054b68026ae0bfae789d9a10b23daf35cc90fa"},
      {"geometry_msgs/msg/PoseStamped",
       "RIHS01_10f3786d7d40fd2b54367835614bff85d4ad3b5dab62bf8bca0cc232d73b4cd8"},
      {"geometry_msgs/msg/Point",
       "RIHS01_6963084842a9b04494d6b2941d11444708d892da2f4b09843b9c43f42a7f6881"},
      {"geometry_msgs/msg/Quaternion",
       "RIHS01_8a765f66778c8ff7c8ab94afcc590a2ed5325a1d9a076ffff38fbce36f458684"},
      {"nav_msgs/msg/Path",
       "RIHS01_1957a5bb3cee5da65c4e52e52b65a93df227efce4c20f8458b36e73066ca334b"},
      {"rosgraph_msgs/msg/Clock",
       "RIHS01_692f7a66e93a3c83e71765d033b60349ba68023a8c689a79e48078bcb5c58564"},
      // as recorded in ros2/rosbag2's test bag rosbag2_cpp/test/rosbag2_cpp/bags/only_topics.mcap
      {"rcl_interfaces/msg/Log",
       "RIHS01_e28ce254ca8abc06abf92773b74602cdbf116ed34fbaf294fb9f81da9f318eac"},
      // Jazzy's rcl_interfaces services: a service's request and response are messages of
      // namespace srv. As listed in two public sources that agree: a Go ROS 2 client's static
      // table of Jazzy hashes ("sedpTypeHashStatic", whose ListParameters_Response entry lacks
      // one hex digit) and a MoonBit ROS 2 workspace's type-hash test (ListParameters). These
      // cover every parameter message but ParameterEvent. (Newer distros' generated C headers
      // carry other values for the same definitions.)
      {"rcl_interfaces/srv/ListParameters_Request",
       "RIHS01_a1b0b5d6b967a5b8ac5bc8563c3ea678f349e312a6a4967227c5a96bc5ce38df"},
      {"rcl_interfaces/srv/ListParameters_Response",
       "RIHS01_31b937b82de3612426be79f231e386259f97e8dc843e3f2845288b4bfa296bdd"},
      {"rcl_interfaces/srv/GetParameters_Response",
       "RIHS01_9fa773b46e39cc5d02db6224d8fd520bb9caeeffc2b27c96c1e59431baba9f2a"},
      {"rcl_interfaces/srv/GetParameterTypes_Response",
       "RIHS01_ac1335dce67c478e669434f6ac2fbff34fcd529580f272d3006785ba8b54e47f"},
      {"rcl_interfaces/srv/SetParameters_Request",
       "RIHS01_130d46386b7e84ea9ecf60608a4d83cbe5e5cb7c6cc5b712b7a4e3a6c254e932"},
      {"rcl_interfaces/srv/SetParameters_Response",
       "RIHS01_7a0e8140a0b8d98308fa81a5403a766e610af29a239caf54b7553227906fc266"},
      {"rcl_interfaces/srv/SetParametersAtomically_Response",
       "RIHS01_31b1a38c5b0b9d893ee24da45f69638f4561c78461d82d52750f429b534502b8"},
      {"rcl_interfaces/srv/DescribeParameters_Response",
       "RIHS01_ad6747319613c6131589e062e095b469a46cc764f7d0f12a001a49e6cd893995"},
  };
  for (const auto& [name, hash] : jazzy) EXPECT_STREQ(get(name).type_hash, hash) << name;
  for (const TypeInfo* t : iahrl::idl::all_types()) {
    const std::string h = t->type_hash;
    EXPECT_EQ(h.size(), 71u) << t->ros_name << ": " << h;
    EXPECT_EQ(h.rfind("RIHS01_", 0), 0u) << t->ros_name;
    EXPECT_EQ(h.find_first_not_of("0123456789abcdef", 7), std::string::npos) << t->ros_name;
  }
}

TEST(TypeTable, GidLayoutsOfJazzyAndHumble) {
  EXPECT_EQ(get("rmw_dds_common/msg/Gid").cdr_size, 16u);
  const auto humble = iahrl::idl::types_of_rmw_dds_common_humble();
  const auto gid = std::find_if(humble.begin(), humble.end(), [](const TypeInfo& t) {
    return std::string(t.ros_name) == "rmw_dds_common/msg/Gid";
  });
  ASSERT_NE(gid, humble.end());
  EXPECT_EQ(gid->cdr_size, 24u);
  EXPECT_STREQ(gid->dds_name, "rmw_dds_common::msg::dds_::Gid_");
  std::unique_ptr<eprosima::fastdds::dds::TopicDataType> type(gid->make_type());
  EXPECT_STREQ(type->getName(), "rmw_dds_common::msg::dds_::Gid_");
}

TEST(TypeTable, DefinitionsFollowTheRos2msgSchemaEncoding) {
  const std::string sep = "\n" + std::string(80, '=') + "\n";
  const std::string header = get("std_msgs/msg/Header").definition;
  // The root .msg text comes first, verbatim, then its dependency.
  EXPECT_EQ(header.rfind("# Stamp and coordinate frame", 0), 0u);
  EXPECT_LT(header.find("string frame_id"), header.find("MSG: "));
  EXPECT_NE(header.find(sep + "MSG: builtin_interfaces/Time\n"), std::string::npos);

  const std::string path = get("nav_msgs/msg/Path").definition;
  for (const char* dep :
       {"std_msgs/Header", "builtin_interfaces/Time", "geometry_msgs/PoseStamped",
        "geometry_msgs/Pose", "geometry_msgs/Point", "geometry_msgs/Quaternion"}) {
    const std::string line = sep + "MSG: " + dep + "\n";
    const auto first = path.find(line);
    EXPECT_NE(first, std::string::npos) << dep;
    EXPECT_EQ(path.find(line, first + 1), std::string::npos) << dep << " listed twice";
  }
  const std::string humble_info = iahrl::idl::types_of_rmw_dds_common_humble()[2].definition;
  EXPECT_NE(humble_info.find("MSG: rmw_dds_common/Gid"), std::string::npos);
  EXPECT_EQ(humble_info.find("rmw_dds_common_humble"), std::string::npos);
}

TEST(TypeTable, EveryTopicMessageCarriesItsStep) {
  for (const TypeInfo* t : iahrl::idl::all_types()) {
    const std::string name = t->ros_name;
    if (name.rfind("iahrl_msgs/", 0) != 0) continue;
    // Element types are parts of messages, not messages on topics.
    if (name.ends_with("/StepStamp") || name.ends_with("/ObjectState") ||
        name.ends_with("/PredictedTrajectory") || name.ends_with("/Behavior") ||
        name.ends_with("/Lane")) {
      continue;
    }
    EXPECT_NE(std::string(t->definition).find("StepStamp stamp"), std::string::npos) << name;
    if (t->plain) {
      EXPECT_STREQ(t->fields[0].path, "stamp.step") << name;
    }
  }
}

TEST(LayoutCheck, RejectsAPaddedPlainTypeNamingIt) {
  const auto types = iahrl::idl::types_of_iahrl_test_msgs();
  const auto padded = std::find_if(types.begin(), types.end(), [](const TypeInfo& t) {
    return std::string(t.ros_name) == "iahrl_test_msgs/msg/Padded";
  });
  ASSERT_NE(padded, types.end());
  EXPECT_TRUE(padded->plain);
  EXPECT_EQ(padded->cpp_size, 40u);
  EXPECT_EQ(padded->cdr_size, 28u);
  try {
    iahrl::idl::check_plain_layout(*padded);
    FAIL() << "a padded type passed the layout check";
  } catch (const iahrl::idl::LayoutError& e) {
    EXPECT_NE(std::string(e.what()).find("iahrl_test_msgs/msg/Padded"), std::string::npos);
  }
  EXPECT_THROW(iahrl::idl::check_plain_layout(get("std_msgs/msg/Header")), iahrl::idl::LayoutError);
}

// A payload no decoder accepts (here a bad encapsulation header) is
// refused by every registered type support with false, never an exception out of a reader's take
// (iahrl/idl/guarded_type.hpp; tests/fuzz/fuzz_checks found the throw).
TEST(TypeTable, EveryTypeSupportRefusesAMalformedPayloadWithoutThrowing) {
  for (const iahrl::idl::TypeInfo* t : iahrl::idl::all_types()) {
    std::unique_ptr<eprosima::fastdds::dds::TopicDataType> type(t->make_type());
    for (const uint8_t fill : {uint8_t{0x07}, uint8_t{0xff}}) {
      eprosima::fastrtps::rtps::SerializedPayload_t payload(4096);
      std::fill(payload.data, payload.data + 4096, fill);  // the header's first byte not zero
      payload.length = 4096;
      void* data = type->createData();
      bool ok = true;
      EXPECT_NO_THROW(ok = type->deserialize(&payload, data)) << t->ros_name;
      EXPECT_FALSE(ok) << t->ros_name << " decoded a payload with a bad header";
      type->deleteData(data);
    }
  }
}

}  // namespace
