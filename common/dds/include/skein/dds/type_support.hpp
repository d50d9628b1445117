#pragma once
// The type support every topic registers: fastddsgen's, except that bytes which are not a sample
// of the type are refused instead of thrown. The generated deserialize catches only Fast CDR's
// NotEnoughMemoryException; its BadParamException (a boolean byte that is neither 0 nor 1, an
// unknown encapsulation) would escape from a reader's take() on Fast DDS's listener thread and
// end the process: one malformed sample on the domain would stop every agent.
#include <fastcdr/exceptions/Exception.h>
#include <fastdds/rtps/common/SerializedPayload.h>

namespace skein::dds {

template <typename Generated>
class CheckedTypeSupport : public Generated {
 public:
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    try {
      return Generated::deserialize(payload, data);
    } catch (const eprosima::fastcdr::exception::Exception&) {
      return false;  // as the generated code answers a sample cut short
    }
  }
};

}  // namespace skein::dds
