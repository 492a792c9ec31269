// Zenoh-style key expressions and their mapping onto DDS partitions.
//
// Pure C++: no DDS here; the session layer, the transport and the clients share it.
//
// Grammar (a subset of Zenoh's key-expression language, docs/transport.md):
//   key_expr := level ( '/' level )*
//   level    := chunk | '*' | '**'
//   chunk    := [A-Za-z0-9_.-]{1,64}
// - Levels are separated by exactly one '/': no leading or trailing '/', no empty level.
// - '*' matches exactly one level; '**' matches any number of levels, zero included. Both are
//   whole levels only ("a*" or "*a" are rejected).
// - Canon form as Zenoh requires it: "**/**" is rejected (write "**") and "**/*" is rejected
//   (write "*/**"), so that two different strings never denote the same set of keys.
// - At most 255 characters in all.
// Deliberately not supported: Zenoh's sub-chunk wildcard "$*" and verbatim chunks ("@..."); the
// characters '$', '@', '?', '#', '[', ']', '\\' and whitespace are rejected, which also keeps every
// key free of the characters fnmatch treats specially.
//
// A key is a key expression without wildcards (IsConcrete()).
//
// DDS mapping: a writer publishing on key "a/b/c/stream" sits in partition "a/b/c"
// (WriterPartition) on the topic named after the last level (the stream). Fast DDS matches
// partitions with fnmatch(3) without FNM_PATHNAME, so its '*' also crosses '/'. A reader therefore
// asks for ReaderPartitions(pattern), a set of fnmatch patterns that accepts at least every
// partition a matching key can live in, and then filters each sample exactly with Matches().
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "common/status.h"

namespace parasim {

class KeyExpr {
 public:
  static constexpr std::size_t kMaxLength = 255;
  static constexpr std::size_t kMaxChunkLength = 64;

  /// Parses and validates `text`. The error (INVALID_ARGUMENT) quotes the expression, says which
  /// level is wrong and what is allowed.
  static StatusOr<KeyExpr> Parse(std::string_view text);

  /// As Parse, but throws std::invalid_argument with the same message; for expressions built
  /// from constants and already-validated identifiers.
  explicit KeyExpr(std::string_view text);

  const std::string& str() const { return text_; }
  const std::vector<std::string>& levels() const { return levels_; }
  std::size_t size() const { return levels_.size(); }
  /// True if no level is '*' or '**'.
  bool IsConcrete() const { return concrete_; }

  friend bool operator==(const KeyExpr& a, const KeyExpr& b) { return a.text_ == b.text_; }
  friend bool operator!=(const KeyExpr& a, const KeyExpr& b) { return !(a == b); }

 private:
  KeyExpr() = default;

  std::string text_;
  std::vector<std::string> levels_;
  bool concrete_ = true;
};

/// Checks that `chunk` is an identifier (a server, session, client or request id, a mission
/// name): common/identifier.h's rule, which also makes it a safe file-name component. The error
/// names `what` ("session id") and the rule.
Status ValidateChunk(std::string_view chunk, std::string_view what);

/// True if at least one key belongs to both sets (Zenoh's intersection, symmetric).
bool Intersects(const KeyExpr& a, const KeyExpr& b);

/// True if every key of `b` also belongs to `a` (Zenoh's inclusion).
bool Includes(const KeyExpr& a, const KeyExpr& b);

/// True if the concrete `key` belongs to `pattern`. Throws std::invalid_argument if `key` has a
/// wildcard (that is a pattern, use Intersects or Includes).
bool Matches(const KeyExpr& pattern, const KeyExpr& key);

/// The DDS partition of a writer publishing on the concrete `key`: every level but the last one,
/// e.g. "parasim/srv1/s42" for "parasim/srv1/s42/state". Throws std::invalid_argument if `key`
/// has a wildcard or fewer than two levels (the partition would be DDS' default partition "").
std::string WriterPartition(const KeyExpr& key);

/// The fnmatch partition patterns a reader of `pattern` must ask for: for every key K with
/// Matches(pattern, K), fnmatch(p, WriterPartition(K), 0) == 0 for at least one returned p.
/// '*' and '**' levels become fnmatch '*' (merged with one neighbouring '/' for '**', which may
/// match no level); a trailing '**' adds the partition where it matches no level. The result may
/// accept more (fnmatch's '*' crosses '/'), so the reader filters samples with Matches. An empty
/// result means that no publishable key can match: create no reader (an empty partition list
/// would be DDS' default partition).
std::vector<std::string> ReaderPartitions(const KeyExpr& pattern);

/// Stream names: the last level of a session's keys, parasim/<server>/<session>/<stream>.
inline constexpr std::string_view kStateStream = "state";
inline constexpr std::string_view kEventsStream = "events";
inline constexpr std::string_view kInfoStream = "info";
/// Server-level streams: parasim/<server>/<stream>.
inline constexpr std::string_view kServerInfoStream = "server";
inline constexpr std::string_view kHealthStream = "health";
inline constexpr std::string_view kCommandStream = "command";
inline constexpr std::string_view kReplyStream = "reply";

/// The root level of every parasim key.
inline constexpr std::string_view kKeyRoot = "parasim";

/// "parasim/<server_id>/<session_id>/<stream>"; INVALID_ARGUMENT if an id is not a valid chunk.
/// This is how a reader rebuilds the key of a received sample from its key fields.
StatusOr<KeyExpr> SessionKey(std::string_view server_id, std::string_view session_id,
                             std::string_view stream);

/// "parasim/<server_id>/<stream>"; INVALID_ARGUMENT if server_id is not a valid chunk.
StatusOr<KeyExpr> ServerKey(std::string_view server_id, std::string_view stream);

}  // namespace parasim
