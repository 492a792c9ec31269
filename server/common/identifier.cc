#include "common/identifier.h"

namespace parasim {

const char* const kIdentifierRule = "1 to 64 characters from [A-Za-z0-9_.-], not starting with '.'";

namespace {

bool IsIdentifierChar(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
         c == '-' || c == '.';
}

std::string Hex(unsigned char u) {
  static const char* kHex = "0123456789abcdef";
  return std::string("\\x") + kHex[u >> 4] + kHex[u & 0xf];
}

std::string DescribeChar(char c) {
  const auto u = static_cast<unsigned char>(c);
  if (c == ' ') return "a space";
  if (c == '/') return "'/' (a path separator)";
  if (c == '\\') return "'\\' (a path separator on Windows)";
  if (u == 0) return "a NUL byte";
  if (u < 0x20 || u == 0x7f) return "the control character " + Hex(u);
  if (u >= 0x80) return "the non-ASCII byte " + Hex(u);
  return std::string("'") + c + "'";
}

// Why `id` is not an identifier, or "" if it is one.
std::string Problem(std::string_view id) {
  if (id.empty()) return "it is empty";
  if (id.size() > kMaxIdentifierLength) {
    return "it is " + std::to_string(id.size()) + " characters long";
  }
  for (std::size_t i = 0; i < id.size(); ++i) {
    if (!IsIdentifierChar(id[i])) {
      return "it contains " + DescribeChar(id[i]) + " at character " + std::to_string(i + 1);
    }
  }
  if (id.find_first_not_of('.') == std::string_view::npos) {
    return "it is made of dots only, which names a folder or its parent, not a file";
  }
  if (id.front() == '.') return "it starts with '.', which would make a hidden file";
  return "";
}

}  // namespace

std::string PrintableExcerpt(std::string_view text, std::size_t max_chars) {
  std::string out;
  for (char c : text) {
    if (out.size() >= max_chars) return out + "...";
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u >= 0x7f) {
      out += Hex(u);
    } else {
      out += c;
    }
  }
  return out;
}

Status ValidateIdentifier(std::string_view id, std::string_view what) {
  const std::string problem = Problem(id);
  if (problem.empty()) return OkStatus();
  return InvalidArgumentError("invalid " + std::string(what) + " '" + PrintableExcerpt(id) +
                              "': " + problem + "; allowed: " + kIdentifierRule);
}

bool IsIdentifier(std::string_view id) { return Problem(id).empty(); }

}  // namespace parasim
