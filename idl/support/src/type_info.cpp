#include "iahrl/idl/type_info.hpp"

#include <memory>

#include <fastdds/dds/topic/TopicDataType.hpp>

namespace iahrl::idl {

const TypeInfo* find_type(std::string_view name) {
  for (const TypeInfo* t : all_types()) {
    if (name == t->ros_name || name == t->dds_name) return t;
  }
  return nullptr;
}

void check_plain_layout(const TypeInfo& info) {
  const std::string name = info.ros_name;
  if (!info.plain) throw LayoutError(name + ": not a plain type (has strings or sequences)");
  std::unique_ptr<eprosima::fastdds::dds::TopicDataType> type(info.make_type());
  if (!type->is_plain()) throw LayoutError(name + ": type support reports is_plain() false");
  if (!type->is_bounded()) throw LayoutError(name + ": type support reports is_bounded() false");
  // m_typeSize is the maximum serialized size plus the 4-byte encapsulation header, rounded by
  // some fastddsgen versions to a multiple of 4.
  const std::size_t serialized = type->m_typeSize - 4;
  if (serialized < info.cdr_size || serialized > info.cdr_size + 3) {
    throw LayoutError(name + ": type support serializes " + std::to_string(serialized) +
                      " bytes but the XCDR1 size is " + std::to_string(info.cdr_size));
  }
  if (info.cpp_size != info.cdr_size) {
    throw LayoutError(name + ": C++ layout has padding: sizeof is " +
                      std::to_string(info.cpp_size) + " bytes, XCDR1 size " +
                      std::to_string(info.cdr_size));
  }
}

}  // namespace iahrl::idl
