// The input format of command_fuzzer: a sequence of commands as the server's command reader
// receives them. Each record is a 2-byte little-endian length n and n bytes: one serialized
// parasim::idl::Command sample (4 bytes of CDR encapsulation, then the sample), the payload a
// DataReader hands to the type support. At most kMaxCommands records are read; an incomplete
// last record is taken as it is (a payload cut short).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace parasim::fuzz {

/// Commands of one input at most: one input is one short session's life (see command_fuzzer.cc
/// for the bound on its work).
constexpr std::size_t kMaxCommands = 12;

inline std::vector<std::vector<uint8_t>> SplitRecords(const uint8_t* data, std::size_t size) {
  std::vector<std::vector<uint8_t>> records;
  std::size_t at = 0;
  while (records.size() < kMaxCommands && at + 2 <= size) {
    const std::size_t n = data[at] | static_cast<std::size_t>(data[at + 1]) << 8;
    at += 2;
    const std::size_t take = std::min(n, size - at);
    records.emplace_back(data + at, data + at + take);
    at += take;
  }
  return records;
}

inline std::vector<uint8_t> JoinRecords(const std::vector<std::vector<uint8_t>>& records) {
  std::vector<uint8_t> out;
  for (const std::vector<uint8_t>& r : records) {
    out.push_back(static_cast<uint8_t>(r.size() & 0xff));
    out.push_back(static_cast<uint8_t>(r.size() >> 8));
    out.insert(out.end(), r.begin(), r.end());
  }
  return out;
}

}  // namespace parasim::fuzz
