#include "transport/qos.h"

#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <set>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

#include "transport/dds_error.h"

#ifndef PARASIM_DEFAULT_QOS_FILE
#error "PARASIM_DEFAULT_QOS_FILE must be defined by the build (server/transport/CMakeLists.txt)"
#endif

namespace parasim::transport {

const char* RoleName(Role role) {
  switch (role) {
    case Role::kState:
      return "state";
    case Role::kEvents:
      return "events";
    case Role::kInfo:
      return "info";
    case Role::kCommand:
      return "command";
    case Role::kReply:
      return "reply";
    case Role::kStateFrame:
      return "state_frame";
    case Role::kSensors:
      return "sensors";
  }
  return "unknown";
}

std::string WriterProfile(Role role) {
  return std::string("parasim.") + RoleName(role) + ".writer";
}

std::string ReaderProfile(Role role) {
  return std::string("parasim.") + RoleName(role) + ".reader";
}

std::string DefaultQosFile() {
  if (const char* env = std::getenv("PARASIM_QOS_FILE"); env != nullptr && *env != '\0') {
    return env;
  }
  return PARASIM_DEFAULT_QOS_FILE;
}

void LoadQosProfiles(const std::string& path) {
  static std::mutex mutex;
  static std::set<std::string> loaded;

  std::error_code ec;
  const std::filesystem::path canonical = std::filesystem::weakly_canonical(path, ec);
  const std::string key = ec ? path : canonical.string();

  std::lock_guard<std::mutex> lock(mutex);
  if (loaded.count(key) != 0) return;
  if (!std::filesystem::is_regular_file(key)) {
    throw DdsError("LoadQosProfiles: '" + path +
                   "' is not a readable file; set PARASIM_QOS_FILE to config/qos/parasim_qos.xml");
  }
  auto* factory = eprosima::fastdds::dds::DomainParticipantFactory::get_instance();
  if (factory->load_XML_profiles_file(key) != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
    throw DdsError("DomainParticipantFactory::load_XML_profiles_file('" + key +
                   "') failed: the XML is not valid Fast DDS 2.9 profiles (Fast DDS' log, category "
                   "XMLPARSER, names the element)");
  }
  loaded.insert(key);
}

}  // namespace parasim::transport
