// A fingerprint of bytes: 64-bit FNV-1a (Fowler, Noll, Vo), as "fnv1a64:<16 hex digits>". It
// tells contents apart (a mission a checkpoint belongs to, a checkpoint's own integrity); it is
// not a cryptographic hash and authenticates nothing.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

namespace parasim {

class Fingerprint {
 public:
  /// Adds bytes. Parts added one by one are framed by their length, so that ("ab", "c") and
  /// ("a", "bc") differ.
  Fingerprint& AddPart(std::string_view bytes) {
    std::uint64_t n = bytes.size();
    for (int i = 0; i < 8; ++i, n >>= 8) AddByte(static_cast<unsigned char>(n & 0xff));
    return Add(bytes);
  }
  /// Adds bytes as they are (a stream of text).
  Fingerprint& Add(std::string_view bytes) {
    for (char c : bytes) AddByte(static_cast<unsigned char>(c));
    return *this;
  }
  std::uint64_t value() const { return hash_; }
  std::string Text() const {
    char text[32];
    std::snprintf(text, sizeof text, "fnv1a64:%016llx", static_cast<unsigned long long>(hash_));
    return text;
  }

 private:
  void AddByte(unsigned char byte) {
    hash_ ^= byte;
    hash_ *= 0x100000001b3ULL;
  }
  std::uint64_t hash_ = 0xcbf29ce484222325ULL;
};

}  // namespace parasim
