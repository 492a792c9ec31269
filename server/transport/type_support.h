// The type support parasim registers for each generated IDL type (topics.cc): fastddsgen's, made
// safe for what arrives from the network and for concurrent writers.
#pragma once

#include <fastdds/rtps/common/InstanceHandle.h>
#include <fastdds/rtps/common/SerializedPayload.h>

#include <exception>
#include <mutex>

namespace parasim::transport {

/// PubSubType (one of the classes fastddsgen generates in parasimPubSubTypes.h) with two changes.
///
/// deserialize never throws. The generated one catches only Fast CDR's NotEnoughMemoryException,
/// and Fast DDS calls it on its receive thread or inside take_next_sample without a try: a payload
/// whose encapsulation is not CDR (first byte not 0: BadParamException from read_encapsulation),
/// from any peer on the domain, would terminate the process. Any exception is caught here, and
/// the sample, whole or partly read, is reset to its default value before false is returned:
/// Fast DDS 2.9 ignores the result and still delivers the sample, which then holds empty ids
/// (no server or session addresses it) and no part of an earlier sample read into the same
/// object.
///
/// getKey is serialized. The generated one serializes the key into a buffer of the type object
/// and hashes it with an MD5 object of the type object: one of each per registered type, shared
/// by every writer and reader of that type in the participant. Fast DDS calls getKey under the one
/// writer's (or reader's) lock, so two sessions' workers writing their State at once would mix
/// their keys and write to the wrong instance. The lock makes each getKey whole.
template <typename PubSubType>
class ParasimTypeSupport : public PubSubType {
 public:
  using Sample = typename PubSubType::type;

  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    bool ok = false;
    try {
      ok = PubSubType::deserialize(payload, data);
    } catch (const std::exception&) {
      ok = false;
    }
    if (!ok) *static_cast<Sample*>(data) = Sample();
    return ok;
  }

  bool getKey(void* data, eprosima::fastrtps::rtps::InstanceHandle_t* handle,
              bool force_md5) override {
    std::lock_guard<std::mutex> lock(key_mutex_);  // guards the base's key buffer and MD5
    return PubSubType::getKey(data, handle, force_md5);
  }

 private:
  std::mutex key_mutex_;
};

}  // namespace parasim::transport
