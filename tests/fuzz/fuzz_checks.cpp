// What a foreign peer's sample goes through before a driving component reads it: the first byte
// picks one of the driving messages, the rest is its XCDR1 payload (header included), decoded by
// the type support iahrl registers for it (as a reader's take does) and, when it decodes, checked
// by driving::check (the subscriptions' validation hook). Nothing may come out.

#include <cstdint>
#include <cstring>
#include <memory>

#include <fastdds/dds/topic/TopicDataType.hpp>
#include <fastdds/rtps/common/SerializedPayload.h>

#include "iahrl/driving/checks.hpp"
#include "iahrl/idl/type_info.hpp"

namespace {

namespace msg = iahrl_msgs::msg;

template <class Msg>
void decode_and_check(const uint8_t* data, std::size_t size) {
  static const iahrl::idl::TypeInfo& info = iahrl::idl::MsgTraits<Msg>::info();
  static const std::unique_ptr<eprosima::fastdds::dds::TopicDataType> type(info.make_type());
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<uint32_t>(size));
  if (size) std::memcpy(payload.data, data, size);
  payload.length = static_cast<uint32_t>(size);
  auto sample = std::make_unique<Msg>();
  if (!type->deserialize(&payload, sample.get())) return;
  (void)iahrl::driving::check(*sample);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const uint8_t* p = data + 1;
  const std::size_t n = size - 1;
  switch (data[0] % 10) {
    case 0:
      decode_and_check<msg::EgoState>(p, n);
      break;
    case 1:
      decode_and_check<msg::ObjectArray>(p, n);
      break;
    case 2:
      decode_and_check<msg::PredictedObjects>(p, n);
      break;
    case 3:
      decode_and_check<msg::Behaviors>(p, n);
      break;
    case 4:
      decode_and_check<msg::StepResult>(p, n);
      break;
    case 5:
      decode_and_check<msg::ControlCommand>(p, n);
      break;
    case 6:
      decode_and_check<msg::Decision>(p, n);
      break;
    case 7:
      decode_and_check<msg::ReferencePath>(p, n);
      break;
    case 8:
      decode_and_check<msg::LaneMap>(p, n);
      break;
    default:
      decode_and_check<msg::TaskInfo>(p, n);
      break;
  }
  return 0;
}
