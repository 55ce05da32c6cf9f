#pragma once
// Run-time description of every message type built from idl/: names, plainness, sizes, the
// ros2msg definition and, for plain types, the offsets of every primitive leaf. Generated per
// package by tools/cmake/msg_meta.py; all packages together are listed by all_types().

#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>

namespace eprosima::fastdds::dds {
class TopicDataType;
}

namespace iahrl::idl {

// Primitive kinds of a plain type's leaves.
enum class Prim : uint8_t {
  kBool,
  kInt8,
  kUint8,
  kInt16,
  kUint16,
  kInt32,
  kUint32,
  kInt64,
  kUint64,
  kFloat32,
  kFloat64
};

// Size in bytes of one element of a primitive kind.
constexpr std::size_t prim_size(Prim p) noexcept {
  switch (p) {
    case Prim::kBool:
    case Prim::kInt8:
    case Prim::kUint8:
      return 1;
    case Prim::kInt16:
    case Prim::kUint16:
      return 2;
    case Prim::kInt32:
    case Prim::kUint32:
    case Prim::kFloat32:
      return 4;
    case Prim::kInt64:
    case Prim::kUint64:
    case Prim::kFloat64:
      return 8;
  }
  return 0;
}

// One primitive leaf (or fixed array of primitives) of a plain type.
struct Field {
  const char* path;  // e.g. "objects[3].x_m"
  Prim prim;
  uint32_t cpp_offset;  // byte offset in the generated C++ class
  uint32_t cdr_offset;  // byte offset in the XCDR1 payload, after the encapsulation header
  uint32_t count;       // 1 for a scalar, N for a fixed array
};

struct TypeInfo {
  const char* ros_name;    // "iahrl_msgs/msg/EgoState"
  const char* dds_name;    // "iahrl_msgs::msg::dds_::EgoState_" (registered on the wire)
  const char* package;     // the idl/ package that built it (differs for distro variants)
  bool plain;              // no strings or sequences anywhere: eligible for loans
  std::size_t cpp_size;    // sizeof of the generated class (plain types, else 0)
  std::size_t cpp_align;   // alignof of the generated class (plain types, else 0)
  std::size_t cdr_size;    // XCDR1 serialized size (plain types, else 0)
  const char* definition;  // ros2msg text: the .msg, then each dependency after a ===/MSG: line
  const char* type_hash;   // "RIHS01_<sha256 hex>" (REP 2011), as Jazzy's rosidl computes it
  std::span<const Field> fields;
  // A new Fast DDS type support registered under dds_name; the caller owns it (TypeSupport).
  eprosima::fastdds::dds::TopicDataType* (*make_type)();
};

// Compile-time facts of a generated message class T, specialised in <pkg>/msg/<snake_name>.hpp:
//   using PubSubType;  static constexpr bool plain;  static const TypeInfo& info();
template <class T>
struct MsgTraits;

// A message class from idl/ whose <pkg>/msg/<snake_name>.hpp is included.
template <class T>
concept Message = requires {
  MsgTraits<T>::plain;
};

// Thrown when a plain type's generated type support or layout disagrees with its description.
class LayoutError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Every type of every package built into this program, packages in build order.
std::span<const TypeInfo* const> all_types();

// The type with this ROS name ("pkg/msg/T") or DDS name ("pkg::msg::dds_::T_"); the first
// package that defines it wins. nullptr when unknown.
const TypeInfo* find_type(std::string_view name);

// Checks a plain type at first use: its type support reports is_plain() and is_bounded(), and
// sizeof equals the XCDR1 size that type support computes. Throws LayoutError naming the type.
void check_plain_layout(const TypeInfo& info);

}  // namespace iahrl::idl
