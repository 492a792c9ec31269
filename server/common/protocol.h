// The protocol's enumerations, each defined once, by a table: the server (session, transport), the
// client library and the tools share these types, and every conversion to and from the wire types
// generated from idl/parasim.idl is generated from the same tables (transport/idl_enums.h), by
// enumerator name. tests/common/protocol_test.cc reads idl/parasim.idl and checks that each table
// lists exactly the IDL's enumerators in the IDL's order, so the IDL stays the contract and no side
// can drift from it.
//
// A table is X(CppEnumerator, IDL_ENUMERATOR, "meaning"). Appending is how the protocol grows:
// the wire carries an enumerator's position, so an entry is never removed or reordered.
#pragma once

#include <cstddef>
#include <initializer_list>
#include <optional>
#include <string_view>
#include <type_traits>

#define PARASIM_PARACHUTE_STATUSES(X)           \
  X(kStowed, STOWED, "packed, no drag")         \
  X(kInflating, INFLATING, "canopy filling")    \
  X(kOpen, OPEN, "fully inflated at its stage") \
  X(kReleased, RELEASED, "cut away from the vehicle")

#define PARASIM_CLOCK_MODES(X)                                                 \
  X(kRealTime, REAL_TIME, "simulated time follows wall time times time_scale") \
  X(kAsFastAsPossible, AS_FAST_AS_POSSIBLE, "no pacing")                       \
  X(kLockstep, LOCKSTEP, "advances only on STEP and RUN_UNTIL")

#define PARASIM_SESSION_STATUSES(X)                             \
  X(kCreated, CREATED, "mission loaded, not started")           \
  X(kRunning, RUNNING, "advancing")                             \
  X(kPaused, PAUSED, "held by PAUSE")                           \
  X(kFinished, FINISHED, "reached the end of the mission")      \
  X(kFaulted, FAULTED, "stopped by an error, see fault_reason") \
  X(kOffered, OFFERED, "an earlier lifetime's run at its last checkpoint: RESTORE or DELETE it")

#define PARASIM_EVENT_KINDS(X)                                                                   \
  X(kTimelineEvent, TIMELINE_EVENT, "a mission timeline entry fired")                            \
  X(kParachuteDeployed, PARACHUTE_DEPLOYED, "a parachute left its bag")                          \
  X(kParachuteLineStretch, PARACHUTE_LINE_STRETCH, "suspension lines taut")                      \
  X(kParachuteInflated, PARACHUTE_INFLATED, "canopy at its full area of the stage")              \
  X(kParachuteDisreefed, PARACHUTE_DISREEFED, "moved to the next reefing stage")                 \
  X(kParachuteReleased, PARACHUTE_RELEASED, "cut away")                                          \
  X(kBridleCut, BRIDLE_CUT, "one or more bridle legs cut")                                       \
  X(kPeakLoad, PEAK_LOAD, "the largest riser force of an inflation")                             \
  X(kTouchdown, TOUCHDOWN, "altitude reached ground level or the stop altitude")                 \
  X(kSessionStatusChanged, SESSION_STATUS_CHANGED, "the session's status changed")               \
  X(kSessionFault, SESSION_FAULT, "the session faulted; message holds the reason")               \
  X(kCommandApplied, COMMAND_APPLIED, "a command changed the simulation")                        \
  X(kAnomaly, ANOMALY, "a physically implausible result: the run is not to be trusted")          \
  X(kLockstepWatchdog, LOCKSTEP_WATCHDOG, "a lockstep session got no STEP in its watchdog time") \
  X(kRunFinished, RUN_FINISHED, "a run of a campaign session finished: its outcome")

#define PARASIM_COMMAND_KINDS(X)                                             \
  X(kCreate, CREATE, "create a session")                                     \
  X(kStart, START, "CREATED -> RUNNING")                                     \
  X(kPause, PAUSE, "RUNNING -> PAUSED; cancels a STEP or RUN_UNTIL")         \
  X(kResume, RESUME, "PAUSED -> RUNNING")                                    \
  X(kStep, STEP, "advance by samples or by a duration")                      \
  X(kRunUntil, RUN_UNTIL, "advance until a condition is met")                \
  X(kDeploy, DEPLOY, "deploy a parachute now")                               \
  X(kDisreef, DISREEF, "move a parachute to its next reefing stage now")     \
  X(kRelease, RELEASE, "cut a parachute away")                               \
  X(kCutBridle, CUT_BRIDLE, "cut bridle legs of a parachute")                \
  X(kSet, SET, "set a parameter")                                            \
  X(kReset, RESET, "back to the initial conditions; cancels a long command") \
  X(kDelete, DELETE, "destroy the session; cancels a long command")          \
  X(kList, LIST, "list the server's sessions")                               \
  X(kGet, GET, "current state and info of one session")                      \
  X(kCheckpoint, CHECKPOINT, "write the session's checkpoint now")           \
  X(kRestore, RESTORE, "a session from a run's latest checkpoint")           \
  X(kFire, FIRE, "fire a pyro channel of the mission")

#define PARASIM_SENSOR_KINDS(X)                                           \
  X(kImu, IMU, "inertial measurement unit: specific force, angular rate") \
  X(kBarometer, BAROMETER, "static pressure and pressure altitude")       \
  X(kGnss, GNSS, "position and velocity fix")

#define PARASIM_UNTIL_KINDS(X)                                   \
  X(kSimTime, UNTIL_SIM_TIME, "sim_time_s >= until_sim_time_s")  \
  X(kAltitude, UNTIL_ALTITUDE, "altitude_m <= until_altitude_m") \
  X(kEvent, UNTIL_EVENT, "an event named until_event was published")

// The reply codes, after abseil's canonical codes, and how to choose one:
#define PARASIM_STATUS_CODES(X)                                                                   \
  X(kOk, OK, "done")                                                                              \
  X(kInvalidArgument, INVALID_ARGUMENT, "the input is wrong whatever the state")                  \
  X(kNotFound, NOT_FOUND, "a named thing does not exist")                                         \
  X(kAlreadyExists, ALREADY_EXISTS, "a thing to create exists")                                   \
  X(kFailedPrecondition, FAILED_PRECONDITION, "not allowed in the current state")                 \
  X(kResourceExhausted, RESOURCE_EXHAUSTED, "a limit was reached")                                \
  X(kInternal, INTERNAL, "an invariant of the program broke (a bug)")                             \
  X(kUnavailable, UNAVAILABLE, "the server cannot be reached or is stopping")                     \
  X(kDeadlineExceeded, DEADLINE_EXCEEDED, "no answer in time")                                    \
  X(kSessionFaulted, SESSION_FAULTED,                                                             \
    "the simulation failed (solver, model or timeline): the session is FAULTED; RESET or DELETE") \
  X(kCancelled, CANCELLED,                                                                        \
    "a STEP or RUN_UNTIL was cut short by PAUSE, RESET, DELETE or shutdown")                      \
  X(kPermissionDenied, PERMISSION_DENIED,                                                         \
    "the sender's role may not give this command (docs/security.md)")

namespace parasim::protocol {

#define PARASIM_ENUMERATOR(cpp, idl, meaning) cpp,
enum class ParachuteStatus { PARASIM_PARACHUTE_STATUSES(PARASIM_ENUMERATOR) };
enum class ClockMode { PARASIM_CLOCK_MODES(PARASIM_ENUMERATOR) };
enum class SessionStatus { PARASIM_SESSION_STATUSES(PARASIM_ENUMERATOR) };
enum class EventKind { PARASIM_EVENT_KINDS(PARASIM_ENUMERATOR) };
enum class CommandKind { PARASIM_COMMAND_KINDS(PARASIM_ENUMERATOR) };
enum class UntilKind { PARASIM_UNTIL_KINDS(PARASIM_ENUMERATOR) };
enum class SensorKind { PARASIM_SENSOR_KINDS(PARASIM_ENUMERATOR) };
#undef PARASIM_ENUMERATOR

/// The IDL enumerator's name of a value ("LOCKSTEP", "PARACHUTE_DEPLOYED"), or nullptr for a value
/// outside the table; and its meaning.
#define PARASIM_NAME_CASE(cpp, idl, meaning) \
  case Enum::cpp:                            \
    return #idl;
#define PARASIM_MEANING_CASE(cpp, idl, meaning) \
  case Enum::cpp:                               \
    return meaning;
#define PARASIM_DEFINE_NAMES(EnumType, TABLE)                                   \
  constexpr const char* IdlName(EnumType value) {                               \
    using Enum = EnumType;                                                      \
    switch (value) { TABLE(PARASIM_NAME_CASE) }                                 \
    return nullptr;                                                             \
  }                                                                             \
  constexpr const char* Meaning(EnumType value) {                               \
    using Enum = EnumType;                                                      \
    switch (value) { TABLE(PARASIM_MEANING_CASE) }                              \
    return nullptr;                                                             \
  }                                                                             \
  constexpr std::size_t CountOf(EnumType) {                                     \
    return std::initializer_list<const char*>{TABLE(PARASIM_NAME_LIST)}.size(); \
  }
#define PARASIM_NAME_LIST(cpp, idl, meaning) #idl,

PARASIM_DEFINE_NAMES(ParachuteStatus, PARASIM_PARACHUTE_STATUSES)
PARASIM_DEFINE_NAMES(ClockMode, PARASIM_CLOCK_MODES)
PARASIM_DEFINE_NAMES(SessionStatus, PARASIM_SESSION_STATUSES)
PARASIM_DEFINE_NAMES(EventKind, PARASIM_EVENT_KINDS)
PARASIM_DEFINE_NAMES(CommandKind, PARASIM_COMMAND_KINDS)
PARASIM_DEFINE_NAMES(UntilKind, PARASIM_UNTIL_KINDS)
PARASIM_DEFINE_NAMES(SensorKind, PARASIM_SENSOR_KINDS)

/// Every value of an enumeration, in table order.
template <typename Enum>
constexpr std::size_t kCount = CountOf(Enum{});

/// The value whose IDL name is `name` (exact spelling), if any.
template <typename Enum>
std::optional<Enum> FromIdlName(std::string_view name) {
  for (std::size_t i = 0; i < kCount<Enum>; ++i) {
    const Enum value = static_cast<Enum>(i);
    if (name == IdlName(value)) return value;
  }
  return std::nullopt;
}

/// Whether a number read from the wire is a value of the table.
template <typename Enum>
constexpr bool IsValid(std::underlying_type_t<Enum> raw) {
  return raw >= 0 && static_cast<std::size_t>(raw) < kCount<Enum>;
}

/// SET wind: the highest steady wind speed a session accepts (m/s). The strongest winds measured
/// near the ground are about 113 m/s (a gust, 1996); beyond this bound a value is a typing error,
/// and 1e300 would fault the session's solver. Not configurable: the client checks it too.
inline constexpr double kMaxWindSpeed_m_s = 150;

}  // namespace parasim::protocol
