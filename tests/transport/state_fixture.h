// Deterministic State samples shared by the loopback helper (writer) and the test (reader), so
// that the reader can check every field of what it received.
#pragma once

#include <string>
#include <vector>

#include "parasim.h"

namespace parasim::transport::testing {

/// A State for (server_id, session_id, seq) in which every field has a distinct value that
/// depends on all three (no field is left at its default), with 1 to 8 parachutes.
parasim::idl::State MakeState(const std::string& server_id, const std::string& session_id,
                              unsigned long long seq);

/// Names and values of the fields where `a` and `b` differ; empty if they are equal (doubles
/// compared bitwise: the wire format must not change them).
std::vector<std::string> StateDifferences(const parasim::idl::State& a,
                                          const parasim::idl::State& b);

}  // namespace parasim::transport::testing
