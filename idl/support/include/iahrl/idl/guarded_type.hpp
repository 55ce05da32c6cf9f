#pragma once
// The type support every registered type gets (tools/cmake/msg_meta.py's make_<T>()): the
// generated one, whose deserialize() returns false for every payload it cannot decode. fastddsgen's
// code catches only a payload that runs out of bytes; a bad encapsulation header or a bool that is
// neither 0 nor 1, which any foreign peer can send, would otherwise throw out of a reader's take
// and stop the component that took it (found by tests/fuzz/fuzz_checks).

#include <exception>

#include <fastdds/rtps/common/SerializedPayload.h>

namespace iahrl::idl {

template <class PubSub>
class Guarded final : public PubSub {
 public:
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    try {
      return PubSub::deserialize(payload, data);
    } catch (const std::exception&) {
      return false;
    }
  }
};

}  // namespace iahrl::idl
