// Conversions between the protocol's enumerations (common/protocol.h) and the wire types that
// fastddsgen generates from idl/parasim.idl, generated from the protocol's tables by enumerator
// name: an enumerator the IDL lacks fails to compile, and the static_asserts below fail when the
// IDL's order differs from the table's (the wire carries positions). Shared by the server's
// conversion and the client library; includes generated type support, so transport code only.
#pragma once

#include <cstdint>
#include <optional>

#include "common/protocol.h"
#include "common/status.h"
#include "parasim.h"  // generated from idl/parasim.idl

namespace parasim::transport {

#define PARASIM_TO_IDL_CASE(cpp, idl_name, meaning) \
  case Enum::cpp:                                   \
    return idl::idl_name;
#define PARASIM_FROM_IDL_CASE(cpp, idl_name, meaning) \
  case idl::idl_name:                                 \
    return Enum::cpp;
#define PARASIM_POSITION_CHECK(cpp, idl_name, meaning)                                    \
  static_assert(                                                                          \
      static_cast<std::uint32_t>(idl::idl_name) == static_cast<std::uint32_t>(Enum::cpp), \
      "idl/parasim.idl lists " #idl_name " at another position than common/protocol.h");

// ToIdl(value) and FromIdl(wire) for one enumeration; FromIdl returns nothing for a number the
// table does not know (a newer peer, or garbage).
#define PARASIM_DEFINE_IDL_CONVERSIONS(EnumType, IdlType, TABLE)         \
  inline idl::IdlType ToIdl(EnumType value) {                            \
    using Enum = EnumType;                                               \
    switch (value) { TABLE(PARASIM_TO_IDL_CASE) }                        \
    return static_cast<idl::IdlType>(static_cast<std::uint32_t>(value)); \
  }                                                                      \
  inline std::optional<EnumType> FromIdl(idl::IdlType value) {           \
    using Enum = EnumType;                                               \
    switch (value) {                                                     \
      TABLE(PARASIM_FROM_IDL_CASE)                                       \
      default:                                                           \
        break;                                                           \
    }                                                                    \
    return std::nullopt;                                                 \
  }                                                                      \
  namespace position_checks_##IdlType {                                  \
    using Enum = EnumType;                                               \
    TABLE(PARASIM_POSITION_CHECK)                                        \
  }

PARASIM_DEFINE_IDL_CONVERSIONS(protocol::ParachuteStatus, ParachuteStatus,
                               PARASIM_PARACHUTE_STATUSES)
PARASIM_DEFINE_IDL_CONVERSIONS(protocol::ClockMode, ClockMode, PARASIM_CLOCK_MODES)
PARASIM_DEFINE_IDL_CONVERSIONS(protocol::SessionStatus, SessionStatus, PARASIM_SESSION_STATUSES)
PARASIM_DEFINE_IDL_CONVERSIONS(protocol::EventKind, EventKind, PARASIM_EVENT_KINDS)
PARASIM_DEFINE_IDL_CONVERSIONS(protocol::CommandKind, CommandKind, PARASIM_COMMAND_KINDS)
PARASIM_DEFINE_IDL_CONVERSIONS(protocol::UntilKind, UntilKind, PARASIM_UNTIL_KINDS)
PARASIM_DEFINE_IDL_CONVERSIONS(StatusCode, ReplyCode, PARASIM_STATUS_CODES)
PARASIM_DEFINE_IDL_CONVERSIONS(protocol::SensorKind, SensorKind, PARASIM_SENSOR_KINDS)

}  // namespace parasim::transport
