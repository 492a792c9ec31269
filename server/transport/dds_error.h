// The error the transport layer throws when a Fast DDS call fails while setting up or tearing
// down entities. The message names the failing call, its arguments and, where known, the fix.
#pragma once

#include <stdexcept>

#include <fastrtps/types/TypesBase.h>

namespace parasim::transport {

/// "OK", "TIMEOUT", ...: the name of a Fast DDS return code, for messages.
const char* RetcodeName(const eprosima::fastrtps::types::ReturnCode_t& rc);

class DdsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace parasim::transport
