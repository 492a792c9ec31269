// QoS profiles by role. The values live in config/qos/parasim_qos.xml (docs/transport.md says
// why each was chosen); code refers to them only by the names below.
#pragma once

#include <string>

namespace parasim::transport {

/// What an endpoint carries; each role has one writer and one reader profile.
enum class Role {
  kState,    // State, latest value per session
  kEvents,   // Event, the last 32 per session
  kInfo,     // SessionInfo and ServerInfo: the catalog, latest value per instance
  kCommand,  // Command, request
  kReply,    // Reply, response
  kStateFrame,  // StateFrame: the state stream of many sessions in batches
  kSensors,  // SensorSample, the last 64 per sensor (docs/hil.md)
};

const char* RoleName(Role role);
/// "parasim.<role>.writer" / "parasim.<role>.reader".
std::string WriterProfile(Role role);
std::string ReaderProfile(Role role);

/// Participant on a network: builtin transports, multicast discovery.
inline constexpr char kParticipantProfile[] = "parasim.participant";
/// Participant for tests and one-host setups: unicast discovery through 127.0.0.1, UDP bound to
/// 127.0.0.1, no shared memory.
inline constexpr char kLoopbackParticipantProfile[] = "parasim.participant.loopback";
/// A state reader that wants the live stream only (best effort, volatile).
inline constexpr char kStateReaderBestEffortProfile[] = "parasim.state.reader.best_effort";

/// The profiles file: $PARASIM_QOS_FILE if set, else config/qos/parasim_qos.xml of the source
/// tree this library was built from.
std::string DefaultQosFile();

/// Loads the XML profiles in `path` into Fast DDS (process-wide). Loading a file that was
/// already loaded does nothing. Throws DdsError naming the file if Fast DDS rejects it (the
/// reason goes to Fast DDS' log, see fastdds_log.h).
void LoadQosProfiles(const std::string& path);

}  // namespace parasim::transport
